#include "dem/simulation.h"

#include <cmath>
#include <numbers>

#include "dem/bead_grid.h"
#include "dem/contact_laws.h"
#include "dem/errors.h"
#include "dem/limits.h"
#include "dem/neighbor_list.h"
#include "dem/placement.h"
#include "dem/restitution.h"

namespace pipeflow::dem {

using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------
// Effects and derived constants

Effects Effects::for_scene(const SceneSpec& scene, const WallGeometry& wall) {
  Effects e;
  e.normal_damping = scene.material.restitution < 1.0;
  e.damping_model = scene.material.normal_damping;
  e.tangential = scene.material.friction > 0.0;
  e.friction_cap = scene.material.friction_cap;
  e.beads = !wall.beads.empty();
  e.gravity = scene.gravity != 0.0;
  return e;
}

std::vector<std::string> Effects::names() const {
  std::vector<std::string> names{"hertz", "wall"};
  if (normal_damping)
    names.push_back(damping_model == NormalDamping::viscoelastic ? "damping:viscoelastic"
                                                                 : "damping:constant_restitution");
  if (tangential) {
    names.push_back(friction_cap == FrictionCap::total ? "friction:cap_total" : "friction:cap_spring");
    names.push_back("rotation");
  }
  if (beads) names.push_back("beads");
  if (gravity) names.push_back("gravity");
  return names;
}

namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw ConfigError(message);
}

ContactParams bead_params(const SceneSpec& scene, const Derived& d, const WallGeometry& wall) {
  if (wall.beads.empty()) return {};
  ContactParams p = make_contact_params(scene.material, d.particle_radius, d.particle_mass,
                                        0.5 * wall.bead_diameter, 0);
  if (scene.material.bead_damping == BeadDamping::particle_values) {
    if (scene.material.normal_damping == NormalDamping::viscoelastic) {
      set_viscoelastic_dissipation(p, d.particle_particle.a_n, scene.material);
    } else {
      p.damp_n = d.particle_particle.damp_n;
      p.damp_t = d.particle_particle.damp_t;
    }
  }
  return p;
}

}  // namespace

Derived derive(const SceneSpec& s) {
  const Material& m = s.material;
  require(s.particle_diameter > 0, "particle diameter must be > 0");
  require(m.density > 0, "density must be > 0");
  require(m.young_modulus > 0, "Young's modulus must be > 0");
  require(m.poisson_ratio > limits::kMinPoissonRatio && m.poisson_ratio < limits::kMaxPoissonRatio,
          format_message("Poisson ratio must lie in (%g, %g)", limits::kMinPoissonRatio, limits::kMaxPoissonRatio));
  require(m.friction >= 0, "friction must be >= 0");
  require(m.restitution > 0 && m.restitution <= limits::kMaxRestitution,
          format_message("restitution must lie in (0, %g]", limits::kMaxRestitution));
  require(m.restitution_speed > 0, "restitution speed must be > 0");
  require(s.pipe_diameter > limits::kMinPipeDiameter * s.particle_diameter,
          "the pipe diameter must exceed the particle diameter");
  require(s.pipe_length >= limits::kMinPipeLength * s.particle_diameter,
          format_message("the pipe length must be at least %g particle diameters", limits::kMinPipeLength));
  require(s.duration > 0, "the duration must be > 0");
  require(s.startup_duration >= 0 && s.startup_duration <= s.duration,
          "the startup must lie within the duration");
  require(s.neighbor_skin > 0 && s.neighbor_skin <= limits::kMaxNeighborSkin,
          format_message("the neighbour skin must lie in (0, %g] diameters", limits::kMaxNeighborSkin));
  require(s.max_overlap > 0 && s.max_overlap <= limits::kMaxOverlapLimit,
          format_message("the overlap limit must lie in (0, %g] radii", limits::kMaxOverlapLimit));
  require(std::isfinite(s.gravity), "gravity must be finite");
  require(s.sample_interval > 0, "the sample interval must be > 0");
  require(s.snapshot_interval >= 0, "the snapshot interval must be >= 0");
  require(s.bodies.empty() ? s.count > 0 : true, "a scene needs at least one particle");
  const bool viscoelastic = m.restitution < 1 && m.normal_damping == NormalDamping::viscoelastic;
  if (viscoelastic) require(pade_in_range(m.restitution), "restitution below the range of the Padé approximant");

  Derived d;
  d.particles = s.bodies.empty() ? s.count : s.bodies.size();
  d.particle_radius = 0.5 * s.particle_diameter;
  d.particle_mass = 4.0 / 3.0 * std::numbers::pi * std::pow(d.particle_radius, 3) * m.density;
  d.particle_inertia = 0.4 * d.particle_mass * d.particle_radius * d.particle_radius;
  if (viscoelastic) d.restitution_beta = restitution_beta(m.restitution, m.restitution_speed);
  const double r = d.particle_radius, mass = d.particle_mass;
  d.particle_particle = make_contact_params(m, r, mass, r, mass);
  d.particle_wall = make_contact_params(m, r, mass, 0, 0);

  for (const auto* texture : {&s.texture, &s.startup_texture}) {
    if (texture->kind == TextureKind::none) continue;
    require(texture->wavelength > 0, "the texture wavelength must be > 0");
    require(texture->beads_per_wavelength >= limits::kMinBeadsPerWavelength,
            format_message("a texture needs at least %d bead per wavelength", limits::kMinBeadsPerWavelength));
    require(texture->bead_diameter_ratio > 0, "the bead diameter ratio must be > 0");
    require(std::isfinite(texture->start_angle), "the texture start angle must be finite");
  }
  d.wall = make_wall(s.texture, s.pipe_diameter, s.pipe_length, s.seed);
  d.startup_wall = s.startup_duration > 0
                       ? make_wall(s.startup_texture, s.pipe_diameter, s.pipe_length, s.seed)
                       : d.wall;
  // Beads that narrow the pipe below a particle diameter are allowed (a sieve); beads that fill it are not.
  for (const WallGeometry* wall : {&d.wall, &d.startup_wall})
    require(wall->bead_diameter < wall->diameter,
            format_message("the beads fill the pipe: bead diameter %.6g m is not smaller than the pipe diameter",
                   wall->bead_diameter));
  d.particle_bead = bead_params(s, d, d.wall.beads.empty() ? d.startup_wall : d.wall);

  // The stiffest contact type sets the timestep: pairs, the wall, and beads where there are any.
  d.collision_time = collision_time(d.particle_wall, 1.0);
  if (d.particles > 1) d.collision_time = std::min(d.collision_time, collision_time(d.particle_particle, 1.0));
  if (d.particle_bead.rho_el > 0) d.collision_time = std::min(d.collision_time, collision_time(d.particle_bead, 1.0));
  // tests/dem/test_stability.cpp checks the restitution at this limit.
  d.max_timestep = d.collision_time / limits::kMinStepsPerCollision;
  if (s.timestep) {
    require(*s.timestep > 0, "the timestep must be > 0");
    require(*s.timestep <= d.max_timestep,
            format_message("the timestep exceeds the stable limit T_col(1 m/s)/%g = %.4g s for this scene",
                           limits::kMinStepsPerCollision, d.max_timestep));
    d.timestep = *s.timestep;
    d.timestep_rule = "given by the scene";
  } else {
    require(s.timestep_fraction > 0 && s.timestep_fraction <= 1.0 / limits::kMinStepsPerCollision,
            format_message("the timestep fraction must lie in (0, 1/%g] of the collision time",
                           limits::kMinStepsPerCollision));
    d.timestep = d.collision_time * s.timestep_fraction;
    d.timestep_rule = format_message("T_col(1 m/s)/%.4g of the stiffest contact type (eqn 5)", 1 / s.timestep_fraction);
  }
  d.total_steps = std::llround(s.duration / d.timestep);
  d.startup_steps = std::llround(s.startup_duration / d.timestep);
  require(s.startup_duration == 0 || d.startup_steps > 0, "the startup must last at least one timestep");
  d.slabs = s.slabs > 0 ? s.slabs : std::max(1, static_cast<int>(std::lround(s.pipe_length / s.particle_diameter)));
  d.settle_time = s.settle_time.value_or(s.startup_duration);
  d.neighbor_cutoff = s.particle_diameter * (1.0 + s.neighbor_skin);
  return d;
}

// ---------------------------------------------------------------------------------------------
// State and kernels

class Kernel;

// The sizes the overlap tests need. The kernels copy them into locals, so that their writes to
// forces (doubles too) cannot force the compiler to reload them.
struct Geometry {
  double length = 0, radius = 0, wall_radius = 0, bead_radius = 0, skin = 0;
};

struct WallContact {
  bool touching = false;
  Vector3d shear = Vector3d::Zero();
};
// The beads a body may touch while it stays within a skin of `reference`: beads are fixed, so each
// body's list is rebuilt on its own when that body has moved.
struct BeadList {
  bool valid = false;
  bool touching = false;  // some entry touched at the last force evaluation
  Vector3d reference = Vector3d::Zero();
  std::vector<NeighborList::Entry> entries;  // j is the bead's index
};

struct SimulationState {
  std::vector<Vector3d> x, v, w, f, t;
  // Between calls to advance() v and w are the leapfrog's half-step velocities and f, t the forces
  // not yet applied for the second half kick, so that where a run is cut into calls (the observers'
  // intervals) does not change its trajectory even by rounding. Observers see synchronised copies.
  bool half_step = false;
  mutable bool synchronised_valid = false;
  mutable std::vector<Vector3d> v_synchronised, w_synchronised;
  std::vector<int> image;
  Geometry geometry;
  double inv_mass = 0, inv_inertia = 0, mass = 0, inertia = 0;
  double dt = 0;
  Vector3d gravity = Vector3d::Zero();  // m/s^2
  double overlap_limit = 0;  // m
  ContactParams pp, pw, pb;
  WallGeometry wall;
  BeadGrid beads;
  NeighborList neighbors;
  std::vector<WallContact> wall_contacts;
  std::vector<BeadList> bead_lists;
  std::vector<NeighborList::Entry> bead_scratch;  // the list being replaced, reused between rebuilds
  Effects effects;
  std::unique_ptr<Kernel> kernel;
  std::int64_t step = 0;
  double gravity_displacement = 0;  // sum over bodies and steps of g.v dt: gravity's work / m
  double max_xi = 0;
  long max_xi_body = -1;

  double time() const { return step * dt; }
};

namespace {

// Overlap of a sphere at a with one at b whose radii sum to `contact`: xi > 0 and the unit normal
// from b to a when they touch (for pairs of bodies and for bodies against beads).
inline bool sphere_overlap(const Vector3d& a, const Vector3d& b, double contact, double length, double& xi,
                           Vector3d& n) {
  Vector3d d = a - b;
  d.z() = wrap_axial(d.z(), length);
  const double r2 = d.squaredNorm();
  if (r2 >= contact * contact) return false;
  const double r = std::sqrt(r2);
  xi = contact - r;
  n = d / r;
  return true;
}

// Overlap of a body at p with the cylinder wall; n points from the wall towards the axis.
inline bool wall_overlap(const Vector3d& p, const Geometry& g, double& xi, Vector3d& n) {
  const double r2 = p.x() * p.x() + p.y() * p.y();
  const double inner = g.wall_radius - g.radius;
  if (r2 <= inner * inner) return false;
  const double r = std::sqrt(r2);
  xi = r - inner;
  n = Vector3d(-p.x() / r, -p.y() / r, 0);
  return true;
}

// Whether a body at p can touch a bead at all (anywhere, when the beads narrow the pipe below a
// particle diameter).
inline bool near_beads(const Vector3d& p, const Geometry& g) {
  const double reach = g.wall_radius - g.radius - g.bead_radius;
  return reach <= 0 || p.x() * p.x() + p.y() * p.y() > reach * reach;
}

}  // namespace

class Kernel {
 public:
  virtual ~Kernel() = default;
  // Forces and torques at the current positions; history_dt advances the tangential springs (0 for a
  // re-evaluation that must not count as a step).
  virtual void compute_forces(SimulationState& s, double history_dt) const = 0;
  virtual void advance(SimulationState& s, std::int64_t steps) const = 0;
  // Applies the pending half kick to the state itself (before the forces change for another reason).
  virtual void synchronise(SimulationState& s) const = 0;
  // The velocities at the current step into s.v_synchronised and s.w_synchronised.
  virtual void synchronised_velocities(const SimulationState& s) const = 0;
};

namespace {

// The tangential history of a contact that may have just begun: it starts from zero.
inline Vector3d& current_history(bool& touching, Vector3d& shear) {
  if (!touching) {
    shear.setZero();
    touching = true;
  }
  return shear;
}

template <class Damping, class Tangential, bool kBeads, bool kGravity>
class KernelFor final : public Kernel {
 public:
  void compute_forces(SimulationState& s, double history_dt) const override {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      s.f[i].setZero();
      s.t[i].setZero();
    }
    accumulate_forces(s, history_dt);
  }

  // Velocity Verlet as leapfrog: the half kicks around a step's force evaluation merge into one
  // full kick, fused with the next drift into one pass over the bodies. A call ends after a force
  // evaluation, with the second half kick left to the next call (or to synchronise()).
  void advance(SimulationState& s, std::int64_t steps) const override {
    if (steps <= 0) return;
    kick_and_drift(s, s.half_step ? s.dt : 0.5 * s.dt);
    s.half_step = true;
    s.synchronised_valid = false;
    for (std::int64_t step = 0; step < steps; ++step) {
      accumulate_forces(s, s.dt);
      if (s.max_xi > s.overlap_limit) {
        throw InstabilityError(
            s.time(), s.max_xi_body,
            format_message("overlap of %.4g particle radii exceeds the limit (run.max_overlap); impacts are "
                   "too fast for this timestep or the material too soft",
                   s.max_xi / s.geometry.radius));
      }
      if (step + 1 < steps) kick_and_drift(s, s.dt);
    }
  }

  void synchronise(SimulationState& s) const override {
    if (!s.half_step) return;
    kick(s, 0.5 * s.dt);
    s.half_step = false;
  }

  void synchronised_velocities(const SimulationState& s) const override {
    s.v_synchronised = s.v;
    s.w_synchronised = s.w;
    if (s.half_step) {
      const Kick k(s, 0.5 * s.dt);
      for (std::size_t i = 0; i < s.x.size(); ++i) kick_body(s, i, k, s.v_synchronised[i], s.w_synchronised[i]);
    }
    s.synchronised_valid = true;
  }

 private:
  // What a kick by tau adds, per unit force, per unit torque, and from gravity.
  struct Kick {
    double per_force, per_torque;
    Vector3d gravity;
    Kick(const SimulationState& s, double tau)
        : per_force(tau * s.inv_mass), per_torque(tau * s.inv_inertia), gravity(tau * s.gravity) {}
  };

  [[gnu::always_inline]] static void kick_body(const SimulationState& s, std::size_t i, const Kick& k, Vector3d& v,
                                               Vector3d& w) {
    v += k.per_force * s.f[i];
    if constexpr (kGravity) v += k.gravity;
    if constexpr (Tangential::enabled) w += k.per_torque * s.t[i];
  }
  [[gnu::always_inline]] static void kick_body(SimulationState& s, std::size_t i, const Kick& k) {
    kick_body(s, i, k, s.v[i], s.w[i]);
  }

  static void kick(SimulationState& s, double tau) {
    const Kick k(s, tau);
    for (std::size_t i = 0; i < s.x.size(); ++i) kick_body(s, i, k);
  }

  // Kicks by tau, moves the bodies one step, clears the forces for the next evaluation and checks
  // the neighbour list, all in one pass.
  static void kick_and_drift(SimulationState& s, double tau) {
    const Kick k(s, tau);
    const double dt = s.dt, length = s.geometry.length;
    const std::size_t n = s.x.size();
    NeighborList::DriftCheck drift_check = s.neighbors.start();
    Vector3d sum_v = Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      kick_body(s, i, k);
      Vector3d& x = s.x[i];
      x += dt * s.v[i];
      if constexpr (kGravity) sum_v += s.v[i];
      if (x.z() >= length) {
        x.z() -= length;
        ++s.image[i];
      } else if (x.z() < 0) {
        x.z() += length;
        if (x.z() >= length) x.z() = 0;  // -tiny + L rounds to L
        --s.image[i];
      }
      s.f[i].setZero();
      if constexpr (Tangential::enabled) s.t[i].setZero();
      drift_check.add(s.neighbors.displacement(i, x, s.image[i]));
    }
    if constexpr (kGravity) s.gravity_displacement += s.gravity.dot(sum_v) * dt;
    ++s.step;
    if (!drift_check.finite())
      throw InstabilityError(s.time(), first_non_finite(s.x), "position is NaN or infinite");
    if (s.neighbors.needs_rebuild(drift_check)) s.neighbors.build(s.x, s.image);
  }

  static void accumulate_forces(SimulationState& s, double history_dt) {
    const Geometry g = s.geometry;
    const ContactParams pp = s.pp, pw = s.pw, pb = s.pb;
    const int n_bodies = static_cast<int>(s.x.size());
    double max_xi = 0;
    long max_xi_body = -1;
    auto track_overlap = [&](int i, double xi) {
      if (xi > max_xi) {
        max_xi = xi;
        max_xi_body = i;
      }
    };

    auto& entries = s.neighbors.entries();
    for (int i = 0; i < n_bodies; ++i) {
      const Vector3d xi_position = s.x[i];
      for (int k = s.neighbors.begin(i), end = s.neighbors.begin(i + 1); k < end; ++k) {
        NeighborList::Entry& e = entries[k];
        double xi;
        Vector3d n;
        if (!sphere_overlap(xi_position, s.x[e.j], 2.0 * g.radius, g.length, xi, n)) {
          if (e.touching) e.touching = false;  // contact lost: its history goes
          continue;
        }
        track_overlap(i, xi);
        const double lever = g.radius - 0.5 * xi;
        Vector3d spin = Vector3d::Zero();
        if constexpr (Tangential::enabled) spin = lever * (s.w[i] + s.w[e.j]);
        const ContactForce c = contact_force<Damping, Tangential>(
            pp, n, xi, s.v[i] - s.v[e.j], spin, current_history(e.touching, e.shear), history_dt);
        s.f[i] += c.total;
        s.f[e.j] -= c.total;
        if constexpr (Tangential::enabled) {
          const Vector3d torque = -lever * n.cross(c.tangential);
          s.t[i] += torque;
          s.t[e.j] += torque;
        }
      }
    }

    for (int i = 0; i < n_bodies; ++i) {
      double xi;
      Vector3d n;
      WallContact& wall = s.wall_contacts[i];
      if (wall_overlap(s.x[i], g, xi, n)) {
        track_overlap(i, xi);
        apply_fixed_partner(s, i, g, pw, xi, n, current_history(wall.touching, wall.shear), history_dt);
      } else if (wall.touching) {
        wall.touching = false;
      }
      if constexpr (kBeads) bead_contacts(s, i, g, pb, history_dt, track_overlap);
    }
    s.max_xi = max_xi;
    s.max_xi_body = max_xi_body;
  }

  // A contact with a partner of infinite mass at rest (the wall or a bead).
  [[gnu::always_inline]] static void apply_fixed_partner(SimulationState& s, int i, const Geometry& g,
                                                         const ContactParams& p, double xi, const Vector3d& n,
                                                         Vector3d& shear, double history_dt) {
    const double lever = g.radius - 0.5 * xi;
    Vector3d spin = Vector3d::Zero();
    if constexpr (Tangential::enabled) spin = lever * s.w[i];
    const ContactForce c = contact_force<Damping, Tangential>(p, n, xi, s.v[i], spin, shear, history_dt);
    s.f[i] += c.total;
    if constexpr (Tangential::enabled) s.t[i] -= lever * n.cross(c.tangential);
  }

  template <class Track>
  static void bead_contacts(SimulationState& s, int i, const Geometry& g, const ContactParams& pb,
                            double history_dt, Track& track_overlap) {
    const Vector3d p = s.x[i];
    BeadList& list = s.bead_lists[i];
    if (!near_beads(p, g)) {
      if (list.touching) forget_contacts(list);  // it just left its beads
      return;
    }
    // Beads are fixed: the list holds every bead within reach until the body has moved a whole skin.
    Vector3d moved = p - list.reference;
    moved.z() = wrap_axial(moved.z(), g.length);
    if (!list.valid || moved.squaredNorm() > g.skin * g.skin) rebuild_bead_list(s, i, g);
    list.touching = false;
    for (NeighborList::Entry& e : list.entries) {
      double xi;
      Vector3d n;
      if (!sphere_overlap(p, s.wall.beads[e.j], g.radius + g.bead_radius, g.length, xi, n)) {
        if (e.touching) e.touching = false;
        continue;
      }
      track_overlap(i, xi);
      list.touching = true;
      apply_fixed_partner(s, i, g, pb, xi, n, current_history(e.touching, e.shear), history_dt);
    }
  }

  static void forget_contacts(BeadList& list) {
    for (NeighborList::Entry& e : list.entries) e.touching = false;
    list.touching = false;
  }

  // The beads within contact distance plus the skin, keeping the history of those still listed.
  static void rebuild_bead_list(SimulationState& s, int i, const Geometry& g) {
    BeadList& list = s.bead_lists[i];
    std::swap(list.entries, s.bead_scratch);
    list.entries.clear();
    const Vector3d p = s.x[i];
    const double cutoff = g.radius + g.bead_radius + g.skin;
    s.beads.for_each_near(p.z(), [&](int id, const Vector3d& b) {
      Vector3d d = p - b;
      d.z() = wrap_axial(d.z(), g.length);
      if (d.squaredNorm() >= cutoff * cutoff) return;
      NeighborList::Entry entry{id, false, Vector3d::Zero()};
      for (const NeighborList::Entry& old : s.bead_scratch)
        if (old.j == id) entry = old;
      list.entries.push_back(entry);
    });
    list.reference = p;
    list.valid = true;
  }
};

template <class Damping, class Tangential, bool kBeads>
std::unique_ptr<Kernel> kernel_with_gravity(bool gravity) {
  if (gravity) return std::make_unique<KernelFor<Damping, Tangential, kBeads, true>>();
  return std::make_unique<KernelFor<Damping, Tangential, kBeads, false>>();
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

// Every combination of effects is its own compiled kernel.
std::unique_ptr<Kernel> make_kernel(const Effects& e) {
  if (!e.normal_damping) return kernel_with_tangential<NoDamping>(e);
  if (e.damping_model == NormalDamping::viscoelastic) return kernel_with_tangential<ViscoelasticDamping>(e);
  return kernel_with_tangential<ConstantRestitutionDamping>(e);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Simulation

Simulation::Simulation(const SceneSpec& scene, std::optional<Effects> effects_override)
    : scene_(scene), derived_(derive(scene)), effects_override_(effects_override),
      state_(std::make_unique<SimulationState>()) {
  SimulationState& s = *state_;
  const Derived& d = derived_;
  s.geometry.radius = d.particle_radius;
  s.geometry.length = scene.pipe_length;
  s.geometry.skin = scene.neighbor_skin * scene.particle_diameter;
  s.mass = d.particle_mass;
  s.inertia = d.particle_inertia;
  s.inv_mass = 1.0 / d.particle_mass;
  s.inv_inertia = 1.0 / d.particle_inertia;
  s.dt = d.timestep;
  s.gravity = scene.gravity * scene.gravity_direction.normalized();
  s.overlap_limit = scene.max_overlap * d.particle_radius;
  s.pp = d.particle_particle;
  s.pw = d.particle_wall;

  const std::vector<BodyState> bodies =
      scene.bodies.empty() ? place_randomly(scene.count, d.particle_radius, d.startup_wall, scene.pipe_length,
                                            scene.radial_speed, scene.seed)
                           : scene.bodies;
  for (const BodyState& b : bodies) {
    Vector3d p = b.position;
    p.z() -= scene.pipe_length * std::floor(p.z() / scene.pipe_length);
    if (p.z() >= scene.pipe_length) p.z() = 0;  // -tiny + L rounds to L
    s.x.push_back(p);
    s.v.push_back(b.velocity);
    s.w.push_back(b.angular_velocity);
  }
  const std::size_t n = s.x.size();
  s.f.assign(n, Vector3d::Zero());
  s.t.assign(n, Vector3d::Zero());
  s.image.assign(n, 0);
  s.wall_contacts.assign(n, WallContact{});
  s.bead_lists.assign(n, BeadList{});
  set_wall(d.startup_wall);
}

Simulation::~Simulation() = default;

void Simulation::set_wall(const WallGeometry& wall) {
  SimulationState& s = *state_;
  // The pending half kick belongs to the forces of the old wall.
  if (s.kernel) s.kernel->synchronise(s);
  s.synchronised_valid = false;
  s.wall = wall;
  Geometry& g = s.geometry;
  g.wall_radius = 0.5 * wall.diameter;
  g.bead_radius = 0.5 * wall.bead_diameter;
  s.beads = BeadGrid(wall.beads, g.length, g.radius + g.bead_radius + g.skin);
  s.pb = bead_params(scene_, derived_, wall);
  for (BeadList& list : s.bead_lists) list = BeadList{};  // bead k of another texture is another bead
  s.effects = effects_override_.value_or(Effects::for_scene(scene_, wall));
  s.kernel = make_kernel(s.effects);
  s.neighbors.configure(g.wall_radius, g.length, 2.0 * g.radius, g.skin);
  s.neighbors.build(s.x, s.image);
  s.kernel->compute_forces(s, 0.0);
}

const Effects& Simulation::effects() const { return state_->effects; }
const WallGeometry& Simulation::wall() const { return state_->wall; }
std::size_t Simulation::size() const { return state_->x.size(); }
std::int64_t Simulation::step() const { return state_->step; }
double Simulation::time() const { return state_->time(); }
const std::vector<Vector3d>& Simulation::positions() const { return state_->x; }
const std::vector<Vector3d>& Simulation::velocities() const {
  if (!state_->synchronised_valid) state_->kernel->synchronised_velocities(*state_);
  return state_->v_synchronised;
}
const std::vector<Vector3d>& Simulation::angular_velocities() const {
  if (!state_->synchronised_valid) state_->kernel->synchronised_velocities(*state_);
  return state_->w_synchronised;
}
const std::vector<int>& Simulation::images() const { return state_->image; }
const std::vector<Vector3d>& Simulation::forces() const { return state_->f; }
const std::vector<Vector3d>& Simulation::torques() const { return state_->t; }
double Simulation::max_overlap() const { return state_->max_xi / state_->geometry.radius; }
std::int64_t Simulation::neighbor_rebuilds() const { return state_->neighbors.builds(); }

double Simulation::kinetic_energy_translational() const {
  double sum = 0;
  for (const Vector3d& v : velocities()) sum += v.squaredNorm();
  return 0.5 * state_->mass * sum;
}

double Simulation::kinetic_energy_rotational() const {
  double sum = 0;
  for (const Vector3d& w : angular_velocities()) sum += w.squaredNorm();
  return 0.5 * state_->inertia * sum;
}

double Simulation::elastic_energy() const {
  const SimulationState& s = *state_;
  // U = (2/5) rho_el xi^(5/2) for each contact.
  auto energy = [](const ContactParams& p, double xi) { return 0.4 * p.rho_el * xi * xi * std::sqrt(xi); };
  double sum = 0;
  double xi;
  Vector3d n;
  const Geometry& g = s.geometry;
  for (int i = 0; i < static_cast<int>(s.x.size()); ++i) {
    for (int k = s.neighbors.begin(i); k < s.neighbors.begin(i + 1); ++k)
      if (sphere_overlap(s.x[i], s.x[s.neighbors.entries()[k].j], 2.0 * g.radius, g.length, xi, n))
        sum += energy(s.pp, xi);
    if (wall_overlap(s.x[i], g, xi, n)) sum += energy(s.pw, xi);
    if (near_beads(s.x[i], g))
      s.beads.for_each_near(s.x[i].z(), [&](int, const Vector3d& b) {
        if (sphere_overlap(s.x[i], b, g.radius + g.bead_radius, g.length, xi, n)) sum += energy(s.pb, xi);
      });
  }
  return sum;
}

double Simulation::gravity_work() const {
  return state_->mass * state_->gravity_displacement;
}

void Simulation::advance(std::int64_t steps) { state_->kernel->advance(*state_, steps); }

// ---------------------------------------------------------------------------------------------
// The run loop with its observers

RunOutcome run(Simulation& sim, const std::vector<Observer*>& observers) {
  const Derived& d = sim.derived();
  RunOutcome outcome;
  auto observe_all = [&](bool due_only) {
    for (Observer* o : observers) {
      const std::int64_t every = o->interval();
      if (every <= 0 || (due_only && sim.step() % every != 0)) continue;
      if (!o->observe(sim)) outcome.stopped_by_observer = true;
    }
  };
  for (Observer* o : observers) o->start(sim);
  observe_all(false);
  while (sim.step() < d.total_steps && !outcome.stopped_by_observer) {
    std::int64_t next = d.total_steps;
    if (sim.step() < d.startup_steps) next = std::min(next, d.startup_steps);
    for (const Observer* o : observers)
      if (o->interval() > 0) next = std::min(next, (sim.step() / o->interval() + 1) * o->interval());
    sim.advance(next - sim.step());
    if (sim.step() == d.startup_steps && d.startup_steps > 0) sim.set_wall(d.wall);
    observe_all(true);
  }
  // The last state, when it fell between two intervals.
  if (!outcome.stopped_by_observer)
    for (Observer* o : observers)
      if (o->interval() > 0 && sim.step() % o->interval() != 0 && !o->observe(sim)) outcome.stopped_by_observer = true;
  for (Observer* o : observers) o->finish(sim);
  return outcome;
}

}  // namespace pipeflow::dem
