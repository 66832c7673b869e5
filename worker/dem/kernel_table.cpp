// The table of compiled kernels. Each slot is one physical choice with its options, in the order the
// run summary names them; every combination of options is compiled once, and the effects of a run pick
// one option per slot. Effects::names() reads the same table, so a new model is one entry here.
#include <array>
#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "dem/contact_kernels.h"
#include "dem/contact_laws.h"
#include "dem/integration.h"
#include "dem/kernel.h"

namespace pipeflow::dem {

namespace {

// The options that are not contact laws.
struct CylinderWall {  // every run has the wall, so its slot has this one option
  static constexpr EffectNames<1> names{"wall"};
};
struct NoBeads {
  static constexpr bool enabled = false;
  static constexpr EffectNames<0> names{};
};
struct WithBeads {
  static constexpr bool enabled = true;
  static constexpr EffectNames<1> names{"beads"};
};
struct NoGravity {
  static constexpr bool enabled = false;
  static constexpr EffectNames<0> names{};
};
struct WithGravity {
  static constexpr bool enabled = true;
  static constexpr EffectNames<1> names{"gravity"};
};

// The laws and switches one kernel is compiled from, one per slot. Local to this file, so that every
// kernel built from it is too: the compiler then inlines the contact loops called from one place.
template <class NormalLaw, class WallOption, class DampingLaw, class ClipLaw, class TangentialLaw,
          class BeadsOption, class GravityOption>
struct Model {
  using Normal = NormalLaw;
  using Wall = WallOption;
  using Damping = DampingLaw;
  using Clip = ClipLaw;
  using Tangential = TangentialLaw;
  static constexpr bool beads = BeadsOption::enabled;
  static constexpr bool gravity = GravityOption::enabled;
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

// An option of a slot: its law and whether the effects choose it.
template <class OptionLaw, auto kChosen>
struct Option {
  using Law = OptionLaw;
  static bool chosen(const Effects& e) { return kChosen(e); }
};

// A slot: options of which the effects choose exactly one.
template <class... Options>
struct Slot {
  static constexpr std::size_t size = sizeof...(Options);
  template <std::size_t I>
  using Law = typename std::tuple_element_t<I, std::tuple<Options...>>::Law;

  static std::size_t chosen(const Effects& e) {
    constexpr std::array<bool (*)(const Effects&), size> tests{&Options::chosen...};
    for (std::size_t i = 0; i < size; ++i)
      if (tests[i](e)) return i;
    throw std::logic_error("the effects choose no option of a kernel slot");
  }
  static constexpr std::array<std::span<const std::string_view>, size> names{
      std::span<const std::string_view>(Options::Law::names)...};
};

// Every combination of the slots' options: kernel k takes option digit(k, j) of slot j, k being
// written in the mixed radix of the slot sizes with the last slot as the lowest digit.
template <class... Slots>
struct Table {
  static constexpr std::size_t kernels = (Slots::size * ...);

  static std::size_t index(const Effects& e) {
    std::size_t k = 0;
    ((k = k * Slots::size + Slots::chosen(e)), ...);
    return k;
  }

  static std::vector<std::string> names(const Effects& e) {
    std::vector<std::string> out;
    auto add = [&](std::span<const std::string_view> names) { out.insert(out.end(), names.begin(), names.end()); };
    (add(Slots::names[Slots::chosen(e)]), ...);
    return out;
  }

  static std::unique_ptr<Kernel> make(const Effects& e) {
    static constexpr auto factories = all_factories(std::make_index_sequence<kernels>{});
    return factories[index(e)]();
  }

 private:
  using Factory = std::unique_ptr<Kernel> (*)();
  static constexpr std::array<std::size_t, sizeof...(Slots)> sizes{Slots::size...};

  static constexpr std::size_t digit(std::size_t k, std::size_t slot) {
    for (std::size_t later = sizes.size() - 1; later > slot; --later) k /= sizes[later];
    return k % sizes[slot];
  }

  template <std::size_t K, std::size_t... J>
  static std::unique_ptr<Kernel> build_at(std::index_sequence<J...>) {
    using M = Model<typename std::tuple_element_t<J, std::tuple<Slots...>>::template Law<digit(K, J)>...>;
    return std::make_unique<KernelFor<M>>();
  }
  template <std::size_t K>
  static std::unique_ptr<Kernel> build() {
    return build_at<K>(std::index_sequence_for<Slots...>{});
  }
  template <std::size_t... K>
  static constexpr std::array<Factory, kernels> all_factories(std::index_sequence<K...>) {
    return {&build<K>...};
  }
};

// The table. A new model is one Option in its slot; a new slot also needs its place in Model.
using Kernels = Table<
    Slot<Option<HertzNormal, [](const Effects&) { return true; }>>,
    Slot<Option<CylinderWall, [](const Effects&) { return true; }>>,
    Slot<Option<NoDamping, [](const Effects& e) { return !e.normal_damping; }>,
         Option<ViscoelasticDamping,
                [](const Effects& e) { return e.normal_damping && e.damping_model == NormalDamping::viscoelastic; }>,
         Option<ConstantRestitutionDamping, [](const Effects& e) {
           return e.normal_damping && e.damping_model == NormalDamping::constant_restitution;
         }>>,
    Slot<Option<ClipAtZero, [](const Effects& e) { return e.normal_force_clip; }>,
         Option<NoClip, [](const Effects& e) { return !e.normal_force_clip; }>>,
    Slot<Option<Frictionless, [](const Effects& e) { return !e.tangential; }>,
         Option<CapOnTotal, [](const Effects& e) { return e.tangential && e.friction_cap == FrictionCap::total; }>,
         Option<CapOnSpring, [](const Effects& e) { return e.tangential && e.friction_cap == FrictionCap::spring; }>>,
    Slot<Option<NoBeads, [](const Effects& e) { return !e.beads; }>,
         Option<WithBeads, [](const Effects& e) { return e.beads; }>>,
    Slot<Option<NoGravity, [](const Effects& e) { return !e.gravity; }>,
         Option<WithGravity, [](const Effects& e) { return e.gravity; }>>>;

}  // namespace

std::unique_ptr<Kernel> make_kernel(const Effects& effects) { return Kernels::make(effects); }

std::vector<std::string> Effects::names() const { return Kernels::names(*this); }

}  // namespace pipeflow::dem
