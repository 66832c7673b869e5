#include "dem/measurements.h"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "dem/errors.h"
#include "dem/simulation.h"

namespace pipeflow::dem {

FlowSampler::FlowSampler(std::int64_t interval, int slabs, std::vector<SampleSink*> sinks)
    : interval_(interval), slabs_(slabs), sinks_(std::move(sinks)) {}

bool FlowSampler::observe(const Simulation& sim) {
  if (last_images_.empty()) {
    last_images_ = sim.images();
    last_time_ = sim.time();
  }
  const FlowSample sample = measure_flow(sim, slabs_, last_images_, last_time_);
  last_images_ = sim.images();
  last_time_ = sim.time();
  bool go_on = true;
  for (SampleSink* sink : sinks_) go_on = sink->on_sample(sample) && go_on;
  return go_on;
}

void FlowSampler::restore(State state) {
  last_images_ = std::move(state.last_images);
  last_time_ = state.last_time;
}

FlowSample measure_flow(const Simulation& sim, int slabs, const std::vector<int>& last_images,
                        double last_time) {
  const SceneSpec& scene = sim.scene();
  const Derived& d = sim.derived();
  FlowSample s;
  s.step = sim.step();
  s.time = sim.time();
  s.kinetic_translational = sim.kinetic_energy_translational();
  s.kinetic_rotational = sim.kinetic_energy_rotational();
  s.elastic_energy = sim.elastic_energy();
  s.gravity_work = sim.gravity_work();

  const double length = scene.pipe_length;
  const double slab_height = length / slabs;
  const double particle_volume = d.particle_mass / scene.material.density;
  const double section = 0.25 * std::numbers::pi * scene.pipe_diameter * scene.pipe_diameter;
  std::vector<double> count(slabs, 0.0), sum_down(slabs, 0.0);
  double total_down = 0;
  const auto& x = sim.positions();
  const auto& v = sim.velocities();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const int slab = std::clamp(static_cast<int>(x[i].z() / slab_height), 0, slabs - 1);
    count[slab] += 1;
    sum_down[slab] -= v[i].z();
    total_down -= v[i].z();
  }
  const double n = static_cast<double>(x.size());
  s.mean_axial_velocity = n > 0 ? total_down / n : 0;
  s.mass_flux = d.particle_mass * total_down / length;
  s.packing_fraction.resize(slabs);
  s.axial_velocity.resize(slabs);
  s.slab_mass_flux.resize(slabs);
  for (int k = 0; k < slabs; ++k) {
    s.packing_fraction[k] = count[k] * particle_volume / (section * slab_height);
    s.axial_velocity[k] = count[k] > 0 ? sum_down[k] / count[k] : 0;
    // Eqn 6: rho_p phi v_z pi D^2 / 4, which is the slab's axial momentum over its height.
    s.slab_mass_flux[k] = scene.material.density * s.packing_fraction[k] * s.axial_velocity[k] * section;
  }
  s.mass_flux_z0 = s.slab_mass_flux[0];

  const auto& images = sim.images();
  long crossed_down = 0;
  for (std::size_t i = 0; i < images.size() && i < last_images.size(); ++i) crossed_down += last_images[i] - images[i];
  const double elapsed = s.time - last_time;
  s.seam_flux = elapsed > 0 ? d.particle_mass * crossed_down / elapsed : 0;
  return s;
}

bool EnergyGuard::on_sample(const FlowSample& s) {
  const double mechanical = s.kinetic_translational + s.kinetic_rotational + s.elastic_energy;
  const double balance = mechanical - s.gravity_work;
  if (min_balance_ && energy_scale_ > 0 && balance - *min_balance_ > tolerance_ * energy_scale_) {
    char reason[200];
    std::snprintf(reason, sizeof reason,
                  "energy rose with no source: kinetic + elastic - gravity work grew by %.3g J, more "
                  "than %.3g of the system's energy %.3g J",
                  balance - *min_balance_, tolerance_, energy_scale_);
    throw InstabilityError(s.time, -1, reason);
  }
  min_balance_ = min_balance_ ? std::min(*min_balance_, balance) : balance;
  energy_scale_ = std::max(energy_scale_, mechanical);
  return true;
}

void EnergyGuard::restore(const State& state) {
  min_balance_ = state.min_balance;
  energy_scale_ = state.energy_scale;
}

FlowStatistics::FlowStatistics(double settle_time, JamCriterion jam, bool detect_jams)
    : settle_time_(settle_time), jam_(jam), detect_jams_(detect_jams) {}

bool FlowStatistics::on_sample(const FlowSample& s) {
  if (s.time >= settle_time_) {
    ++count_;
    sum_v_ += s.mean_axial_velocity;
    sum_q_ += s.mass_flux;
    const double deviation = s.mass_flux_z0 - mean_q0_;
    mean_q0_ += deviation / static_cast<double>(count_);
    m2_q0_ += deviation * (s.mass_flux_z0 - mean_q0_);
  }
  if (!detect_jams_ || jam_time_) return !(jam_time_ && jam_.stop_run);
  if (std::abs(s.mean_axial_velocity) < jam_.speed) {
    if (!quiet_since_) quiet_since_ = s.time;
    if (s.time - *quiet_since_ >= jam_.duration) {
      jam_time_ = quiet_since_;
      return !jam_.stop_run;
    }
  } else {
    quiet_since_.reset();
  }
  return true;
}

void FlowStatistics::restore(const State& state) {
  count_ = state.count;
  sum_v_ = state.sum_v;
  sum_q_ = state.sum_q;
  mean_q0_ = state.mean_q0;
  m2_q0_ = state.m2_q0;
  quiet_since_ = state.quiet_since;
  jam_time_ = state.jam_time;
}

double FlowStatistics::mean_axial_velocity() const { return count_ ? sum_v_ / count_ : 0; }
double FlowStatistics::mean_mass_flux() const { return count_ ? sum_q_ / count_ : 0; }
double FlowStatistics::mean_mass_flux_z0() const { return mean_q0_; }
double FlowStatistics::std_mass_flux_z0() const {
  return count_ < 2 ? 0 : std::sqrt(m2_q0_ / static_cast<double>(count_ - 1));
}

}  // namespace pipeflow::dem
