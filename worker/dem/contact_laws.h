#pragma once
// Contact laws as small stateless pieces, composed once per run by template parameters (docs/physics.md
// §3-§5). A slot whose effect the scene does not call for compiles to nothing. Each law carries the
// effect names the run summary lists for it (none for a law that leaves its effect out).
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <string_view>

#include "dem/contact_params.h"
#include "dem/lanes.h"

namespace pipeflow::dem {

template <std::size_t N>
using EffectNames = std::array<std::string_view, N>;

// --- The elastic normal force f_n(xi) and its energy U(xi), with f_n = dU/dxi ---

struct HertzNormal {  // eqn 3: f_n = rho_el xi^(3/2), U = (2/5) rho_el xi^(5/2)
  static constexpr EffectNames<1> names{"hertz"};
  // sqrt_xi is sqrt(xi), which the contact needs for its other laws too. R: double or Lanes.
  template <class R>
  [[gnu::always_inline]] static R force(const ContactParams& p, R xi, R sqrt_xi) {
    return p.rho_el * xi * sqrt_xi;
  }
  static double energy(const ContactParams& p, double xi) { return 0.4 * p.rho_el * xi * xi * std::sqrt(xi); }
};

// --- Normal and tangential damping: gamma_n multiplies dxi/dt, gamma_t the tangential velocity ---

struct NoDamping {  // e = 1
  static constexpr bool enabled = false;
  static constexpr EffectNames<0> names{};
  template <class R>
  static void coefficients(const ContactParams&, R, R& gn, R& gt) {
    gn = gt = R{};
  }
};

struct ViscoelasticDamping {  // eqn 1: gamma = 1.5 A_n rho_el sqrt(xi), and gamma_t = gamma_n
  static constexpr bool enabled = true;
  static constexpr EffectNames<1> names{"damping:viscoelastic"};
  template <class R>
  static void coefficients(const ContactParams& p, R sqrt_xi, R& gn, R& gt) {
    gn = p.damp_n * sqrt_xi;
    gt = p.damp_t * sqrt_xi;
  }
};

struct ConstantRestitutionDamping {  // LIGGGHTS `model hertz`: gamma proportional to xi^(1/4)
  static constexpr bool enabled = true;
  static constexpr EffectNames<1> names{"damping:constant_restitution"};
  template <class R>
  static void coefficients(const ContactParams& p, R sqrt_xi, R& gn, R& gt) {
    const R quarter = root(sqrt_xi);
    gn = p.damp_n * quarter;
    gt = p.damp_t * quarter;
  }
};

// --- How the elastic and the damping force make f_n, and the f_n that loads the Coulomb cap ---

struct ClipAtZero {  // no attraction: the bodies separate when the force reaches zero (delayed recovery)
  static constexpr EffectNames<0> names{};
  static Lanes normal(Lanes elastic, Lanes damping) { return positive_part(elastic - damping); }
  static Lanes load(Lanes fn) { return fn; }  // already >= 0
};

struct NoClip {  // LIGGGHTS `limitForce off`: the damping pulls the bodies together near the end
  static constexpr EffectNames<1> names{"no_force_clip"};
  static Lanes normal(Lanes elastic, Lanes damping) { return elastic - damping; }
  static Lanes load(Lanes fn) { return magnitude(fn); }  // the cap is mu |f_n| while f_n pulls
};

// --- Tangential force from the spring history s, the tangential velocity and the Coulomb cap ---
// Each lane sticks or slides on its own: both forces are computed, and the lane's is kept.

struct Frictionless {  // mu = 0: no tangential force, no torque, no rotation
  static constexpr bool enabled = false;
  static constexpr EffectNames<0> names{};
};

struct CapOnTotal {  // eqn 4: spring plus damping capped at mu f_n (LAMMPS mindlin)
  static constexpr bool enabled = true;
  static constexpr EffectNames<2> names{"friction:cap_total", "rotation"};
  [[gnu::always_inline]] static Lanes3 force(Lanes3& s, const Lanes3& vt, Lanes kt, Lanes gt, Lanes cap) {
    const Lanes3 trial = -kt * s - gt * vt;
    const Lanes trial_sq = dot(trial, trial);
    const LaneBits sticks = trial_sq <= cap * cap;
    const Lanes3 sliding = (cap / root(trial_sq)) * trial;
    s = where(sticks, s, -(sliding + gt * vt) / kt);  // the spring that, with the damping, gives the capped force
    return where(sticks, trial, sliding);
  }
};

struct CapOnSpring {  // LIGGGHTS `tangential history`: only the spring is tested; damping while sticking
  static constexpr bool enabled = true;
  static constexpr EffectNames<2> names{"friction:cap_spring", "rotation"};
  [[gnu::always_inline]] static Lanes3 force(Lanes3& s, const Lanes3& vt, Lanes kt, Lanes gt, Lanes cap) {
    const Lanes3 spring = -kt * s;
    const Lanes spring_sq = dot(spring, spring);
    const LaneBits sticks = spring_sq <= cap * cap;
    const Lanes3 sliding = (cap / root(spring_sq)) * spring;
    s = where(sticks, s, -sliding / kt);
    return where(sticks, spring - gt * vt, sliding);
  }
};

// The force on body i of one contact in each lane. n points from the partner to i; xi > 0 is the
// overlap; v_rel the velocity of i's centre relative to the partner's; spin = a_i w_i + a_j w_j with the
// lever arms a; shear the contact's history, updated here; dt the step.
struct LaneContact {
  Lanes3 total;
  Lanes3 tangential;
};

// Always inlined: it is the body of the innermost loops. The normal law and the clip default to the
// paper's.
template <class Damping, class Tangential, class Normal = HertzNormal, class Clip = ClipAtZero>
[[gnu::always_inline]] inline LaneContact contact_force(const ContactParams& p, const Lanes3& n, Lanes xi,
                                                        const Lanes3& v_rel, const Lanes3& spin, Lanes3& shear,
                                                        double dt) {
  const Lanes sqrt_xi = root(xi);
  Lanes gn, gt;
  Damping::coefficients(p, sqrt_xi, gn, gt);
  Lanes fn = Normal::force(p, xi, sqrt_xi);
  if constexpr (Damping::enabled) fn = Clip::normal(fn, gn * dot(v_rel, n));
  LaneContact out{fn * n, Lanes3{}};
  if constexpr (Tangential::enabled) {
    const Lanes3 v_contact = v_rel - cross(spin, n);
    const Lanes3 vt = v_contact - dot(v_contact, n) * n;
    shear = shear + Lanes{dt, dt} * vt;
    shear = shear - dot(shear, n) * n;  // keep the history in the current tangent plane
    out.tangential = Tangential::force(shear, vt, p.kt_coeff * sqrt_xi, gt, p.friction * Clip::load(fn));
    out.total = out.total + out.tangential;
  }
  return out;
}

// One contact alone, for a caller outside the kernels' loops.
struct ContactForce {
  Eigen::Vector3d total;
  Eigen::Vector3d tangential;
};

template <class Damping, class Tangential, class Normal = HertzNormal, class Clip = ClipAtZero>
ContactForce contact_force(const ContactParams& p, const Eigen::Vector3d& n, double xi, const Eigen::Vector3d& v_rel,
                           const Eigen::Vector3d& spin, Eigen::Vector3d& shear, double dt) {
  Lanes3 lane_shear = lanes(shear, shear);
  const LaneContact c = contact_force<Damping, Tangential, Normal, Clip>(
      p, lanes(n, n), Lanes{xi, xi}, lanes(v_rel, v_rel), lanes(spin, spin), lane_shear, dt);
  shear = lane(lane_shear, 0);
  return {lane(c.total, 0), lane(c.tangential, 0)};
}

}  // namespace pipeflow::dem
