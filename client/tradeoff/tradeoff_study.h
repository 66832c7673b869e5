#pragma once
// What accuracy costs in time (pipeflow tradeoff): the numerical settings a scene is run with, the
// collisions that measure a setting's restitution and energy balance, and the comparison of every
// setting with the reference, the scene as given. No service calls: tradeoff_run.h submits and collects.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pipeflow/v1/scene.pb.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client::tradeoff {

// One numerical setting: what it changes in the reference scene; nothing set is the reference itself.
struct Setting {
  std::string name;                          // "dt = T_col/42", "Y / 10", "skin 0.6 d"
  std::optional<double> timestep_fraction;   // of T_col(1 m/s)
  std::optional<double> softening;           // Young's modulus divided by this, with the timestep it allows
  std::optional<double> neighbor_skin;       // of the particle diameter
};

// The reference first, then the timestep from T_col/30 to T_col/168, Young's modulus / 10 and / 100,
// and the neighbour skin from 0.1 d to 1 d.
std::vector<Setting> settings();

// The reference scene with the setting applied. `resolved` is the reference with every default (for
// Young's modulus). A changed timestep or modulus replaces a timestep the scene gives.
v1::Scene apply(const Setting& setting, const v1::Scene& reference, const v1::Scene& resolved);

// Pairs of spheres of the scene (of `diameter`, its resolved one) head-on at 1 m/s in a wide pipe without
// gravity, with its material and timestep rule: `restitution` 0 keeps the scene's (for e at 1 m/s), 1
// makes the contact elastic (the energy balance). The pairs' gaps differ by fractions of a micrometre,
// so that their contacts start at different phases of a timestep: the error of one collision depends
// on that phase, and the largest over the pairs is the error a flow's collisions see.
inline constexpr int kCollisionPairs = 16;
v1::Scene head_on_collisions(const v1::Scene& scene, double diameter, double restitution = 0);

// e of each pair after the collisions, from the final velocities (N x 3, row-major) of
// head_on_collisions' bodies: the relative speed after over the 1 m/s before.
std::vector<double> restitutions(std::span<const double> final_velocities);

// What the runs of one setting measured.
struct Measured {
  Setting setting;
  double timestep = 0;                 // s, of its flow runs
  std::vector<v1::RunSummary> runs;    // its flow runs over the seeds that succeeded
  std::string failure;                 // why a run did not succeed ("UNSTABLE: ..."); empty if all did
  std::vector<double> restitutions;          // e at 1 m/s, one per pair; empty when the collisions failed
  std::vector<double> elastic_restitutions;  // the same with elastic contacts: the energy balance e^2 - 1
};

// A setting beside the reference: relative errors |x / x_ref - 1|; for e the largest over the pairs
// against the reference's mean, for the energy the largest |E_after / E_before - 1| of its elastic pairs.
struct Compared {
  const Measured* measured = nullptr;
  std::optional<double> restitution;  // e at 1 m/s, mean over the pairs
  std::optional<double> cost;  // wall-clock seconds per simulated second, mean over the seeds
  std::optional<v1::Estimate> mass_flux, sigma;  // Q and sigma(mdot0) over the seeds
  std::optional<double> restitution_error, energy_error, mass_flux_error, sigma_error;
  double largest_error() const;  // of those given; infinite when one is missing (a failed setting)
};

struct Comparison {
  std::vector<Compared> settings;        // the reference first
  std::optional<double> mass_flux_spread, sigma_spread;  // the reference's standard errors, relative: the yardstick
};

// `measured` has the reference first.
Comparison compare(std::span<const Measured> measured);

// The setting of least cost whose every error is within `tolerance`; none if no setting is.
const Compared* cheapest_within(const Comparison& comparison, double tolerance);

}  // namespace pipeflow::client::tradeoff
