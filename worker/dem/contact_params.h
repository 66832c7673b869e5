#pragma once
// Turns material observables (Young's modulus, restitution, ...) into the constants each contact type
// needs (docs/physics.md §3-§5, §7). This is the one place where that conversion happens.
#include <string>

namespace pipeflow::dem {

enum class NormalDamping { viscoelastic, constant_restitution };
enum class FrictionCap { total, spring };
enum class BeadDamping { same_restitution, particle_values };

struct Material {
  double density = 2650;           // kg/m^3
  double young_modulus = 1e8;      // Pa
  double poisson_ratio = 0.24;
  double friction = 0.5;           // Coulomb mu
  double restitution = 0.5;        // e in (0, 1]
  double restitution_speed = 1.0;  // m/s at which e holds
  NormalDamping normal_damping = NormalDamping::viscoelastic;
  FrictionCap friction_cap = FrictionCap::total;
  BeadDamping bead_damping = BeadDamping::same_restitution;
  // Whether the normal force is clipped at zero, so that the damping never pulls the bodies together
  // (the paper's model); false is LIGGGHTS' `limitForce off`.
  bool normal_force_clip = true;
};

// Effective modulus E* = Y / (2 (1 - nu^2)) of two bodies of the same material.
double effective_modulus(const Material& m);
// 8 G* = 4 G / (2 - nu), the Mindlin no-slip stiffness factor.
double mindlin_modulus(const Material& m);

// Constants of one contact type (particle-particle, particle-wall or particle-bead).
struct ContactParams {
  double r_eff = 0;        // m
  double m_eff = 0;        // kg
  double rho_el = 0;       // N m^-3/2: elastic force rho_el xi^(3/2)
  double a_n = 0;          // s: viscoelastic A_n (0 when not viscoelastic)
  double a_t = 0;          // Pa s: A_t = A_n Y / (1 - nu^2)
  double kt_coeff = 0;     // N m^-3/2: k_t = kt_coeff sqrt(xi) = 8 G* sqrt(R_eff xi)
  // Damping coefficients: gamma = coeff * sqrt(xi) (viscoelastic) or coeff * xi^(1/4) (constant
  // restitution). gamma_n multiplies dxi/dt, gamma_t the tangential velocity.
  double damp_n = 0;
  double damp_t = 0;
  double friction = 0;
};

// The constants of a contact between a sphere (r1, m1) and a partner (r2, m2); a partner of infinite
// radius or mass is given as 0 (a wall: r2 = m2 = 0; a fixed bead: m2 = 0).
ContactParams make_contact_params(const Material& material, double r1, double m1, double r2, double m2);

// Sets a viscoelastic A_n (and A_t = A_n Y / (1 - nu^2)) on p, with the damping coefficients that follow.
void set_viscoelastic_dissipation(ContactParams& p, double a_n, const Material& material);

// The undamped Hertz collision time at impact_speed, eqn 5: 3.21 (M_eff / rho_el)^(2/5) v^(-1/5).
double collision_time(const ContactParams& p, double impact_speed);

}  // namespace pipeflow::dem
