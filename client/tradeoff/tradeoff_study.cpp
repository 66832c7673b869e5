#include "tradeoff_study.h"

#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

namespace pipeflow::client::tradeoff {
namespace {

// The mean over the runs and its standard error s / sqrt(n) (0 for one run).
v1::Estimate estimate(std::span<const v1::RunSummary> runs, const std::function<double(const v1::RunSummary&)>& value) {
  double sum = 0, squares = 0;
  for (const v1::RunSummary& run : runs) sum += value(run);
  const double n = static_cast<double>(runs.size()), mean = sum / n;
  for (const v1::RunSummary& run : runs) squares += (value(run) - mean) * (value(run) - mean);
  v1::Estimate result;
  result.set_mean(mean);
  result.set_standard_error(runs.size() > 1 ? std::sqrt(squares / (n - 1) / n) : 0);
  return result;
}

std::optional<double> relative_error(std::optional<double> value, std::optional<double> reference) {
  if (!value || !reference || *reference == 0) return std::nullopt;
  return std::abs(*value / *reference - 1);
}

// The largest error(value) over the values.
double largest(std::span<const double> values, const std::function<double(double)>& error) {
  double result = 0;
  for (const double value : values) result = std::max(result, error(value));
  return result;
}

std::optional<double> mean_of(const std::optional<v1::Estimate>& e) {
  return e ? std::optional(e->mean()) : std::nullopt;
}

}  // namespace

std::vector<Setting> settings() {
  std::vector<Setting> result{{"reference (the scene as given)", {}, {}, {}}};
  for (const double divisor : {30.0, 42.0, 60.0, 168.0})
    result.push_back({"dt = T_col/" + std::to_string(static_cast<int>(divisor)), 1 / divisor, {}, {}});
  for (const double factor : {10.0, 100.0})
    result.push_back({"Y / " + std::to_string(static_cast<int>(factor)) + ", dt = T_col(Y)/84", {}, factor, {}});
  for (const auto& [skin, name] : {std::pair{0.1, "skin 0.1 d"}, {0.6, "skin 0.6 d"}, {1.0, "skin 1 d"}})
    result.push_back({name, {}, {}, skin});
  return result;
}

v1::Scene apply(const Setting& setting, const v1::Scene& reference, const v1::Scene& resolved) {
  v1::Scene scene = reference;
  v1::Run& run = *scene.mutable_run();
  if (setting.timestep_fraction) {
    run.clear_timestep();
    run.set_timestep_fraction(*setting.timestep_fraction);
  }
  if (setting.softening) {
    run.clear_timestep();
    scene.mutable_material()->set_young_modulus(resolved.material().young_modulus() / *setting.softening);
  }
  if (setting.neighbor_skin) run.set_neighbor_skin(*setting.neighbor_skin);
  return scene;
}

v1::Scene head_on_collisions(const v1::Scene& scene, double diameter, double restitution) {
  v1::Scene collision;
  *collision.mutable_material() = scene.material();
  if (restitution > 0) collision.mutable_material()->set_restitution(restitution);
  v1::Particles& particles = *collision.mutable_particles();
  particles.set_diameter(diameter);
  if (scene.particles().has_density()) particles.set_density(scene.particles().density());
  // Centres 2.5 d apart plus an offset in a pipe of 10 d, so that the wall stays 3.7 d from either,
  // pairs 4 d apart along the axis, 0.5 m/s each towards the other. The offsets spread over 17 um in
  // steps of the golden ratio's fraction, more than a step (at most 4 um at 1 m/s) and without a
  // period that a timestep could match.
  const double d = diameter;
  constexpr double kOffsetRange = 17.32e-6, kGolden = 0.6180339887498949;  // m, -
  for (int k = 0; k < kCollisionPairs; ++k) {
    const double offset = kOffsetRange * std::fmod(k * kGolden, 1.0);
    for (const double side : {-1.0, 1.0}) {
      v1::Body& body = *particles.add_bodies();
      body.mutable_position()->set_x(side * (1.25 * d + offset / 2));
      body.mutable_position()->set_z((4 * k + 2) * d);
      body.mutable_velocity()->set_x(-side * 0.5);
    }
  }
  collision.mutable_pipe()->set_diameter_ratio(10);
  collision.mutable_pipe()->set_length(4 * kCollisionPairs * d);
  v1::Run& run = *collision.mutable_run();
  if (scene.run().has_timestep()) run.set_timestep(scene.run().timestep());
  if (scene.run().has_timestep_fraction()) run.set_timestep_fraction(scene.run().timestep_fraction());
  run.set_gravity(0);
  // The gaps close in 1.5 d / (1 m/s); then 2 ms, more than the contact of a material 100 times softer
  // (T_col = 0.32 ms) needs.
  constexpr double kApproachSpeed = 1.0;  // m/s
  run.set_duration((1.5 * d + kOffsetRange) / kApproachSpeed + 2e-3);
  collision.mutable_measure()->set_sample_interval(1e-4);
  return collision;
}

std::vector<double> restitutions(std::span<const double> final_velocities) {
  std::vector<double> result;
  for (std::size_t pair = 0; 6 * pair + 5 < final_velocities.size(); ++pair)
    result.push_back(final_velocities[6 * pair + 3] - final_velocities[6 * pair]);  // v_x: (+x body) - (-x body)
  return result;
}

double Compared::largest_error() const {
  double result = 0;
  for (const std::optional<double>& error : {restitution_error, energy_error, mass_flux_error, sigma_error}) {
    if (!error) return std::numeric_limits<double>::infinity();
    result = std::max(result, *error);
  }
  return result;
}

Comparison compare(std::span<const Measured> measured) {
  Comparison comparison;
  for (const Measured& m : measured) {
    Compared c;
    c.measured = &m;
    if (m.failure.empty() && !m.runs.empty()) {
      c.cost = estimate(m.runs, [](const v1::RunSummary& r) { return r.wall_time() / r.simulated_time(); }).mean();
      c.mass_flux = estimate(m.runs, [](const v1::RunSummary& r) { return r.mass_flux(); });
      c.sigma = estimate(m.runs, [](const v1::RunSummary& r) { return r.mass_flux_z0_sigma(); });
    }
    if (!m.restitutions.empty())
      c.restitution = std::accumulate(m.restitutions.begin(), m.restitutions.end(), 0.0) / m.restitutions.size();
    if (!m.elastic_restitutions.empty())
      c.energy_error = largest(m.elastic_restitutions, [](double e) { return std::abs(e * e - 1); });
    comparison.settings.push_back(c);
  }
  if (comparison.settings.empty()) return comparison;
  const Compared& reference = comparison.settings.front();
  for (Compared& c : comparison.settings) {
    if (reference.restitution && !c.measured->restitutions.empty())
      c.restitution_error = largest(c.measured->restitutions,
                                    [&](double e) { return std::abs(e / *reference.restitution - 1); });
    c.mass_flux_error = relative_error(mean_of(c.mass_flux), mean_of(reference.mass_flux));
    c.sigma_error = relative_error(mean_of(c.sigma), mean_of(reference.sigma));
  }
  if (reference.mass_flux && reference.mass_flux->mean() != 0)
    comparison.mass_flux_spread = reference.mass_flux->standard_error() / reference.mass_flux->mean();
  if (reference.sigma && reference.sigma->mean() != 0)
    comparison.sigma_spread = reference.sigma->standard_error() / reference.sigma->mean();
  return comparison;
}

const Compared* cheapest_within(const Comparison& comparison, double tolerance) {
  const Compared* cheapest = nullptr;
  for (const Compared& c : comparison.settings)
    if (c.cost && c.largest_error() <= tolerance && (!cheapest || *c.cost < *cheapest->cost)) cheapest = &c;
  return cheapest;
}

}  // namespace pipeflow::client::tradeoff
