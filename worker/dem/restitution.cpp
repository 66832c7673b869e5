#include "dem/restitution.h"

#include <array>
#include <cmath>
#include <stdexcept>

namespace pipeflow::dem {

namespace {
// Müller & Pöschel, PRE 84, 021302 (2011): the [3/6] approximant, the one that reproduces the
// paper's A_n and A_t to all printed digits (docs/physics.md §4.4).
constexpr std::array<double, 4> kNumerator{1.0, 1.07232, 0.574198, 0.141552};
constexpr std::array<double, 7> kDenominator{1.0, 1.07232, 1.72765, 1.37842, 1.19449, 0.467273, 0.235585};

template <std::size_t N>
double polynomial(const std::array<double, N>& c, double x) {
  double sum = 0;
  for (std::size_t i = N; i-- > 0;) sum = sum * x + c[i];
  return sum;
}
}  // namespace

double pade_restitution(double v_star) {
  return polynomial(kNumerator, v_star) / polynomial(kDenominator, v_star);
}

// epsilon(0) = 1 and epsilon falls monotonically on [0, kMaxVStar].
constexpr double kMaxVStar = 40;

double pade_min_restitution() { return pade_restitution(kMaxVStar); }

bool pade_in_range(double restitution) { return restitution > pade_min_restitution() && restitution < 1; }

double pade_v_star(double restitution) {
  if (!pade_in_range(restitution))
    throw std::invalid_argument("restitution outside the range of the Padé approximant");
  double lo = 0, hi = kMaxVStar;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (pade_restitution(mid) > restitution ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double restitution_beta(double restitution, double impact_speed) {
  const double v_star = pade_v_star(restitution);
  return v_star * v_star / std::pow(impact_speed, 0.2);
}

double dissipative_constant(double beta, double rho_el, double m_eff) {
  return 2.0 * beta / (3.0 * std::pow(rho_el / m_eff, 0.4));
}

}  // namespace pipeflow::dem
