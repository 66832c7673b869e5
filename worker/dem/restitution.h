#pragma once
// Restitution of viscoelastic Hertz contacts (Müller & Pöschel 2011, [3/6] Padé approximant) and its
// inversion to the dissipative constant A_n (docs/physics.md §4).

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

// beta = v*^2 / v_imp^(1/5), the material constant that fixes epsilon(v) for every contact type.
double restitution_beta(double restitution, double impact_speed);

// A_n = 2 beta / (3 (rho_el / M_eff)^(2/5)) for a contact type with elastic constant rho_el and
// effective mass m_eff.
double dissipative_constant(double beta, double rho_el, double m_eff);

}  // namespace pipeflow::dem
