#pragma once
// Restitution of damped Hertz contacts and its inversion to the damping constants (docs/physics.md §4):
// viscoelastic contacts with the clip by the [3/6] Padé approximant of Müller & Pöschel 2011, every other
// combination of damping and clip from the head-on equation of motion itself.
#include "dem/contact_params.h"

namespace pipeflow::dem {

// epsilon(v*) from the [3/6] Padé approximant, v* = beta^(1/2) v^(1/10).
double pade_restitution(double v_star);

// Whether e lies in the range the approximant can be inverted on, (pade_min_restitution(), 1).
bool pade_in_range(double restitution);
// The lowest restitution the approximant reaches on its bracket (about 1e-5).
double pade_min_restitution();

// The v* > 0 at which pade_restitution(v*) equals e, for e in (0, 1). Bisection: the approximant is
// monotonically decreasing on the bracket.
double pade_v_star(double restitution);

// The restitution of the head-on collision x'' = -x^(3/2) - b x^p x', x(0) = 0, x'(0) = 1: a Hertz
// contact with damping proportional to xi^p, in units of the impact speed v and of
// (M_eff v^2 / rho_el)^(2/5). Viscoelastic damping has p = 1/2 and b = v*^2; constant-restitution
// damping p = 1/4 and b = gamma_n / (M_eff rho_el sqrt(xi))^(1/2), the same at every speed. With the
// clip the force never pulls: the bodies part when it reaches zero. RK4, accurate to 2e-5 in e
// (docs/physics.md §4.3).
double hertz_restitution(NormalDamping damping, double b, bool clip);

// Whether e is a restitution that hertz_damping can reach: e in [kMinCalibratedRestitution, 1).
bool calibration_in_range(double restitution);

// The b at which hertz_restitution(damping, b, clip) equals e, for e in the calibrated range. Bisection:
// e falls monotonically with b.
double hertz_damping(NormalDamping damping, double restitution, bool clip);

// beta = v*^2 / v_imp^(1/5), the material constant that fixes epsilon(v) for every viscoelastic contact
// type: v* from the Padé approximant with the clip, from the equation of motion without.
double restitution_beta(double restitution, double impact_speed, bool clip);

// A_n = 2 beta / (3 (rho_el / M_eff)^(2/5)) for a contact type with elastic constant rho_el and
// effective mass m_eff.
double dissipative_constant(double beta, double rho_el, double m_eff);

}  // namespace pipeflow::dem
