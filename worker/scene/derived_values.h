#pragma once
// The values the core derived for a run, as one named list of the contract's DerivedValue: the summary
// and the HDF5 parameters both report it, so they always agree.
#include <vector>

#include "dem/simulation.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::scene {

std::vector<v1::DerivedValue> derived_values(const dem::Derived& derived);

}  // namespace pipeflow::scene
