#include "dem/contact_kernels.h"
#include "dem/contact_laws.h"
#include "dem/integration.h"
#include "dem/kernel.h"

namespace pipeflow::dem {

namespace {

// The laws and switches one kernel is compiled from. Local to this file, so that every kernel built
// from it is too: the compiler then inlines the contact loops called from one place.
template <class NormalLaw, class DampingLaw, class TangentialLaw, bool kBeads, bool kGravity>
struct Model {
  using Normal = NormalLaw;
  using Damping = DampingLaw;
  using Tangential = TangentialLaw;
  static constexpr bool beads = kBeads;
  static constexpr bool gravity = kGravity;
};

template <class M>
class KernelFor final : public Kernel {
 public:
  void compute_forces(SimulationState& s, double history_dt) const override {
    ContactKernel<M>::compute_forces(s, history_dt);
  }
  void advance(SimulationState& s, std::int64_t steps) const override { VelocityVerlet<M>::advance(s, steps); }
  void synchronise(SimulationState& s) const override { VelocityVerlet<M>::synchronise(s); }
  void synchronised_velocities(const SimulationState& s) const override {
    VelocityVerlet<M>::synchronised_velocities(s);
  }
  double elastic_energy(const SimulationState& s) const override { return ContactKernel<M>::elastic_energy(s); }
};

template <class Damping, class Tangential, bool kBeads>
std::unique_ptr<Kernel> kernel_with_gravity(bool gravity) {
  if (gravity) return std::make_unique<KernelFor<Model<HertzNormal, Damping, Tangential, kBeads, true>>>();
  return std::make_unique<KernelFor<Model<HertzNormal, Damping, Tangential, kBeads, false>>>();
}

template <class Damping, class Tangential>
std::unique_ptr<Kernel> kernel_with_beads(const Effects& e) {
  if (e.beads) return kernel_with_gravity<Damping, Tangential, true>(e.gravity);
  return kernel_with_gravity<Damping, Tangential, false>(e.gravity);
}

template <class Damping>
std::unique_ptr<Kernel> kernel_with_tangential(const Effects& e) {
  if (!e.tangential) return kernel_with_beads<Damping, Frictionless>(e);
  if (e.friction_cap == FrictionCap::total) return kernel_with_beads<Damping, CapOnTotal>(e);
  return kernel_with_beads<Damping, CapOnSpring>(e);
}

}  // namespace

// Every combination of effects is its own compiled kernel.
std::unique_ptr<Kernel> make_kernel(const Effects& e) {
  if (!e.normal_damping) return kernel_with_tangential<NoDamping>(e);
  if (e.damping_model == NormalDamping::viscoelastic) return kernel_with_tangential<ViscoelasticDamping>(e);
  return kernel_with_tangential<ConstantRestitutionDamping>(e);
}

}  // namespace pipeflow::dem
