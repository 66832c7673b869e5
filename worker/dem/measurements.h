#pragma once
// Flow measurements as observers: one sampler computes a FlowSample at each interval and hands it to
// its sinks (statistics, energy guard, file writers, a progress stream).
#include <cstdint>
#include <optional>
#include <vector>

#include "dem/observer.h"
#include "dem/scene_spec.h"

namespace pipeflow::dem {

// Axial quantities are downward positive: a falling packing has positive velocity and flux.
struct FlowSample {
  std::int64_t step = 0;
  double time = 0;                        // s
  double kinetic_translational = 0;       // J
  double kinetic_rotational = 0;          // J
  double elastic_energy = 0;              // J
  double gravity_work = 0;                // J since the start
  double mean_axial_velocity = 0;         // m/s, -<v_z>
  double mass_flux = 0;                   // kg/s, Q = N m <-v_z> / L
  double mass_flux_z0 = 0;                // kg/s, eqn 6 in the slab at z = 0
  double seam_flux = 0;                   // kg/s, mass crossing z = 0 downwards since the last sample
  std::vector<double> packing_fraction;   // per slab, phi(t, z)
  std::vector<double> axial_velocity;     // per slab, m/s, -<v_z>
  std::vector<double> slab_mass_flux;     // per slab, kg/s, eqn 6
};

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  // Returns false to stop the run.
  virtual bool on_sample(const FlowSample& sample) = 0;
};

// Samples the flow every `interval` steps into `slabs` axial slabs.
class FlowSampler : public Observer {
 public:
  FlowSampler(std::int64_t interval, int slabs, std::vector<SampleSink*> sinks);
  std::int64_t interval() const override { return interval_; }
  bool observe(const Simulation& sim) override;

  // What the next sample depends on, for an exact restart.
  struct State {
    std::vector<int> last_images;  // empty before the first sample
    double last_time = 0;
  };
  State state() const { return {last_images_, last_time_}; }
  void restore(State state);

 private:
  std::int64_t interval_;
  int slabs_;
  std::vector<SampleSink*> sinks_;
  std::vector<int> last_images_;
  double last_time_ = 0;
};

// Computes one sample (the sampler calls it; tests may too). last_images and last_time feed seam_flux.
FlowSample measure_flow(const Simulation& sim, int slabs, const std::vector<int>& last_images,
                        double last_time);

// Stops the run when the mechanical energy balance (kinetic + elastic - gravity work) rises by more
// than `tolerance` times the largest mechanical energy seen before: energy from nowhere.
class EnergyGuard : public SampleSink {
 public:
  explicit EnergyGuard(double tolerance = 0.05) : tolerance_(tolerance) {}
  bool on_sample(const FlowSample& sample) override;  // throws InstabilityError

  struct State {
    std::optional<double> min_balance;
    double energy_scale = 0;
  };
  State state() const { return {min_balance_, energy_scale_}; }
  void restore(const State& state);

 private:
  double tolerance_;
  std::optional<double> min_balance_;
  double energy_scale_ = 0;
};

// The run's summary statistics (after the settle time) and jam detection.
class FlowStatistics : public SampleSink {
 public:
  FlowStatistics(double settle_time, JamCriterion jam, bool detect_jams);
  bool on_sample(const FlowSample& sample) override;

  std::int64_t samples() const { return count_; }
  double mean_axial_velocity() const;   // m/s, downward positive
  double mean_mass_flux() const;        // kg/s, Q
  double mean_mass_flux_z0() const;     // kg/s, <mdot_0>
  double std_mass_flux_z0() const;      // kg/s, sigma of mdot_0
  bool jammed() const { return jam_time_.has_value(); }
  std::optional<double> jam_time() const { return jam_time_; }
  // Since when |<v_z>| has stayed below the jam speed (the jam criterion counts from there); empty if not.
  std::optional<double> below_jam_speed_since() const { return quiet_since_; }

  // The accumulators, for an exact restart.
  struct State {
    std::int64_t count = 0;
    double sum_v = 0, sum_q = 0, mean_q0 = 0, m2_q0 = 0;
    std::optional<double> quiet_since, jam_time;
  };
  State state() const { return {count_, sum_v_, sum_q_, mean_q0_, m2_q0_, quiet_since_, jam_time_}; }
  void restore(const State& state);

 private:
  double settle_time_;
  JamCriterion jam_;
  bool detect_jams_;
  std::int64_t count_ = 0;
  double sum_v_ = 0, sum_q_ = 0;
  double mean_q0_ = 0, m2_q0_ = 0;  // Welford's running mean and sum of squared deviations of mdot_0
  std::optional<double> quiet_since_;
  std::optional<double> jam_time_;
};

}  // namespace pipeflow::dem
