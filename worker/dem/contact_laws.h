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

namespace pipeflow::dem {

template <std::size_t N>
using EffectNames = std::array<std::string_view, N>;

// --- The elastic normal force f_n(xi) and its energy U(xi), with f_n = dU/dxi ---

struct HertzNormal {  // eqn 3: f_n = rho_el xi^(3/2), U = (2/5) rho_el xi^(5/2)
  static constexpr EffectNames<1> names{"hertz"};
  // sqrt_xi is sqrt(xi), which the contact needs for its other laws too.
  [[gnu::always_inline]] static double force(const ContactParams& p, double xi, double sqrt_xi) {
    return p.rho_el * xi * sqrt_xi;
  }
  static double energy(const ContactParams& p, double xi) { return 0.4 * p.rho_el * xi * xi * std::sqrt(xi); }
};

// --- Normal and tangential damping: gamma_n multiplies dxi/dt, gamma_t the tangential velocity ---

struct NoDamping {  // e = 1
  static constexpr bool enabled = false;
  static constexpr EffectNames<0> names{};
  static void coefficients(const ContactParams&, double, double& gn, double& gt) { gn = gt = 0; }
};

struct ViscoelasticDamping {  // eqn 1: gamma = 1.5 A_n rho_el sqrt(xi), and gamma_t = gamma_n
  static constexpr bool enabled = true;
  static constexpr EffectNames<1> names{"damping:viscoelastic"};
  static void coefficients(const ContactParams& p, double sqrt_xi, double& gn, double& gt) {
    gn = p.damp_n * sqrt_xi;
    gt = p.damp_t * sqrt_xi;
  }
};

struct ConstantRestitutionDamping {  // LIGGGHTS `model hertz`: gamma proportional to xi^(1/4)
  static constexpr bool enabled = true;
  static constexpr EffectNames<1> names{"damping:constant_restitution"};
  static void coefficients(const ContactParams& p, double sqrt_xi, double& gn, double& gt) {
    const double quarter = std::sqrt(sqrt_xi);
    gn = p.damp_n * quarter;
    gt = p.damp_t * quarter;
  }
};

// --- How the elastic and the damping force make f_n, and the f_n that loads the Coulomb cap ---

struct ClipAtZero {  // no attraction: the bodies separate when the force reaches zero (delayed recovery)
  static constexpr EffectNames<0> names{};
  static double normal(double elastic, double damping) { return std::max(0.0, elastic - damping); }
  static double load(double fn) { return fn; }  // already >= 0
};

struct NoClip {  // LIGGGHTS `limitForce off`: the damping pulls the bodies together near the end
  static constexpr EffectNames<1> names{"no_force_clip"};
  static double normal(double elastic, double damping) { return elastic - damping; }
  static double load(double fn) { return std::abs(fn); }  // the cap is mu |f_n| while f_n pulls
};

// --- Tangential force from the spring history s, the tangential velocity and the Coulomb cap ---

struct Frictionless {  // mu = 0: no tangential force, no torque, no rotation
  static constexpr bool enabled = false;
  static constexpr EffectNames<0> names{};
};

struct CapOnTotal {  // eqn 4: spring plus damping capped at mu f_n (LAMMPS mindlin)
  static constexpr bool enabled = true;
  static constexpr EffectNames<2> names{"friction:cap_total", "rotation"};
  [[gnu::always_inline]] static Eigen::Vector3d force(Eigen::Vector3d& s, const Eigen::Vector3d& vt, double kt,
                                                      double gt, double cap) {
    const Eigen::Vector3d trial = -kt * s - gt * vt;
    const double trial_sq = trial.squaredNorm();
    if (trial_sq <= cap * cap) return trial;
    const Eigen::Vector3d sliding = (cap / std::sqrt(trial_sq)) * trial;
    s = -(sliding + gt * vt) / kt;  // the spring that, with the damping, gives the capped force
    return sliding;
  }
};

struct CapOnSpring {  // LIGGGHTS `tangential history`: only the spring is tested; damping while sticking
  static constexpr bool enabled = true;
  static constexpr EffectNames<2> names{"friction:cap_spring", "rotation"};
  [[gnu::always_inline]] static Eigen::Vector3d force(Eigen::Vector3d& s, const Eigen::Vector3d& vt, double kt,
                                                      double gt, double cap) {
    const Eigen::Vector3d spring = -kt * s;
    const double spring_sq = spring.squaredNorm();
    if (spring_sq <= cap * cap) return spring - gt * vt;
    const Eigen::Vector3d sliding = (cap / std::sqrt(spring_sq)) * spring;
    s = -sliding / kt;
    return sliding;
  }
};

// The force on body i of one contact. n points from the partner to i; xi > 0 is the overlap; v_rel
// the velocity of i's centre relative to the partner's; spin = a_i w_i + a_j w_j with the lever arms
// a; shear the contact's history, updated here; dt the step.
struct ContactForce {
  Eigen::Vector3d total;
  Eigen::Vector3d tangential;
};

// Always inlined: it is the body of the innermost loops. The normal law and the clip default to the
// paper's.
template <class Damping, class Tangential, class Normal = HertzNormal, class Clip = ClipAtZero>
[[gnu::always_inline]] inline ContactForce contact_force(const ContactParams& p, const Eigen::Vector3d& n, double xi,
                                  const Eigen::Vector3d& v_rel, const Eigen::Vector3d& spin,
                                  Eigen::Vector3d& shear, double dt) {
  const double sqrt_xi = std::sqrt(xi);
  double gn, gt;
  Damping::coefficients(p, sqrt_xi, gn, gt);
  double fn = Normal::force(p, xi, sqrt_xi);
  if constexpr (Damping::enabled) fn = Clip::normal(fn, gn * v_rel.dot(n));
  ContactForce out{fn * n, Eigen::Vector3d::Zero()};
  if constexpr (Tangential::enabled) {
    const Eigen::Vector3d v_contact = v_rel - spin.cross(n);
    const Eigen::Vector3d vt = v_contact - v_contact.dot(n) * n;
    shear += vt * dt;
    shear -= shear.dot(n) * n;  // keep the history in the current tangent plane
    out.tangential = Tangential::force(shear, vt, p.kt_coeff * sqrt_xi, gt, p.friction * Clip::load(fn));
    out.total += out.tangential;
  }
  return out;
}

}  // namespace pipeflow::dem
