#include "dem/contact_params.h"

#include <cmath>

#include "dem/restitution.h"

namespace pipeflow::dem {

double effective_modulus(const Material& m) {
  return m.young_modulus / (2.0 * (1.0 - m.poisson_ratio * m.poisson_ratio));
}

double mindlin_modulus(const Material& m) {
  const double shear_modulus = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return 4.0 * shear_modulus / (2.0 - m.poisson_ratio);
}

void set_viscoelastic_dissipation(ContactParams& p, double a_n, const Material& m) {
  p.a_n = a_n;
  p.a_t = a_n * m.young_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio);
  // gamma_n = 1.5 A_n rho_el sqrt(xi) and gamma_t = A_t sqrt(R_eff xi): equal by the paper's choice of A_t.
  p.damp_n = 1.5 * a_n * p.rho_el;
  p.damp_t = p.a_t * std::sqrt(p.r_eff);
}

ContactParams make_contact_params(const Material& m, double r1, double m1, double r2, double m2) {
  ContactParams p;
  p.r_eff = r2 > 0 ? r1 * r2 / (r1 + r2) : r1;
  p.m_eff = m2 > 0 ? m1 * m2 / (m1 + m2) : m1;
  p.rho_el = 4.0 / 3.0 * effective_modulus(m) * std::sqrt(p.r_eff);
  p.kt_coeff = mindlin_modulus(m) * std::sqrt(p.r_eff);
  p.friction = m.friction;
  if (m.restitution >= 1.0) return p;  // elastic: no dissipation

  if (m.normal_damping == NormalDamping::viscoelastic) {
    const double beta = restitution_beta(m.restitution, m.restitution_speed, m.normal_force_clip);
    set_viscoelastic_dissipation(p, dissipative_constant(beta, p.rho_el, p.m_eff), m);
  } else {
    // LIGGGHTS `model hertz`: gamma = c sqrt(S m*) with S_n = 2 E* sqrt(R* xi) = 1.5 rho_el sqrt(xi) and
    // S_t = 8 G* sqrt(R* xi), so gamma = coeff * xi^(1/4). LIGGGHTS takes c = -2 sqrt(5/6) beta_L,
    // beta_L = ln e / sqrt(ln^2 e + pi^2), which gives e without the clip (to 1e-5) but 0.550 for 0.5
    // with it; c here comes from the equation of motion of the chosen clip, b = c sqrt(1.5).
    const double c = hertz_damping(NormalDamping::constant_restitution, m.restitution, m.normal_force_clip) /
                     std::sqrt(1.5);
    const double root_r = std::sqrt(p.r_eff);
    p.damp_n = c * std::sqrt(2.0 * effective_modulus(m) * root_r * p.m_eff);
    p.damp_t = c * std::sqrt(mindlin_modulus(m) * root_r * p.m_eff);
  }
  return p;
}

double collision_time(const ContactParams& p, double impact_speed) {
  return 3.21 * std::pow(p.m_eff / p.rho_el, 0.4) * std::pow(impact_speed, -0.2);
}

}  // namespace pipeflow::dem
