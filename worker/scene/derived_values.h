#pragma once
// The values the core derived for a run, as one named list: the summary and the HDF5 parameters both
// report it, so they always agree.
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "dem/simulation.h"

namespace pipeflow::scene {

struct DerivedValue {
  std::string group;  // "" or the contact type ("particle_particle", "particle_wall", "particle_bead")
  std::string name;   // e.g. "a_n"
  std::variant<double, std::int64_t, std::string> value;
  std::string unit;  // SI, "" when dimensionless or a count
};

std::vector<DerivedValue> derived_values(const dem::Derived& derived);

}  // namespace pipeflow::scene
