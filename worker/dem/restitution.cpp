#include "dem/restitution.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "dem/limits.h"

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

namespace {
// The damping term's power of the overlap, x^p with p = 1/2 or 1/4, by square roots (no pow in the loop).
double damping_power(NormalDamping damping, double x) {
  const double root = std::sqrt(x);
  return damping == NormalDamping::viscoelastic ? root : std::sqrt(root);
}

// The step in units of the elastic time (M_eff/rho_el)^(2/5) v^(-1/5); a contact lasts about 3.2 of them.
// A step ten times finer moves e by at most 1.1e-5 (the error comes from the start and end of the
// contact, where the x^(1/4) damping is not smooth).
constexpr double kCalibrationStep = 1e-3;
// A contact not over by then has e below kMinCalibratedRestitution: at e = 0.01 the slowest
// combination (viscoelastic without the clip) ends at 11 units.
constexpr double kCalibrationTimeLimit = 100;
}  // namespace

double hertz_restitution(NormalDamping damping, double b, bool clip) {
  auto unclipped = [&](double x, double v) {
    const double xp = std::max(x, 0.0);
    return xp * std::sqrt(xp) + b * damping_power(damping, xp) * v;
  };
  auto force = [&](double x, double v) { return clip ? std::max(unclipped(x, v), 0.0) : unclipped(x, v); };
  constexpr double h = kCalibrationStep;
  double x = 0, v = 1;
  for (double t = 0; t < kCalibrationTimeLimit; t += h) {  // RK4 on x'' = -force
    const double a1 = -force(x, v);
    const double a2 = -force(x + 0.5 * h * v, v + 0.5 * h * a1);
    const double a3 = -force(x + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2);
    const double a4 = -force(x + h * (v + 0.5 * h * a2), v + h * a3);
    const double next_x = x + h * (v + h * (a1 + a2 + a3) / 6);
    const double next_v = v + h * (a1 + 2 * a2 + 2 * a3 + a4) / 6;
    // The contact ends where the overlap, or with the clip the unclipped force, reaches zero; the speed
    // there is interpolated within the step.
    if (next_x <= 0) return -(v + x / (x - next_x) * (next_v - v));
    if (clip && next_v < 0) {
      const double f0 = unclipped(x, v), f1 = unclipped(next_x, next_v);
      if (f1 <= 0) return -(v + f0 / (f0 - f1) * (next_v - v));
    }
    x = next_x;
    v = next_v;
  }
  return 0;
}

bool calibration_in_range(double restitution) {
  return restitution >= limits::kMinCalibratedRestitution && restitution < 1;
}

double hertz_damping(NormalDamping damping, double restitution, bool clip) {
  if (!calibration_in_range(restitution))
    throw std::invalid_argument("restitution outside the range of the damping calibration");
  // derive() asks for the same calibration once per contact type: remember the last one.
  struct Calibration {
    NormalDamping damping;
    double restitution;
    bool clip;
    double b;
  };
  thread_local std::optional<Calibration> last;
  if (last && last->damping == damping && last->restitution == restitution && last->clip == clip) return last->b;
  double lo = 0, hi = 1;
  while (hertz_restitution(damping, hi, clip) > restitution) hi *= 2;
  while (hi - lo > 1e-10 * hi) {
    const double mid = 0.5 * (lo + hi);
    (hertz_restitution(damping, mid, clip) > restitution ? lo : hi) = mid;
  }
  last = Calibration{damping, restitution, clip, 0.5 * (lo + hi)};
  return last->b;
}

double restitution_beta(double restitution, double impact_speed, bool clip) {
  const double v_star_squared = clip ? std::pow(pade_v_star(restitution), 2)
                                     : hertz_damping(NormalDamping::viscoelastic, restitution, false);
  return v_star_squared / std::pow(impact_speed, 0.2);
}

double dissipative_constant(double beta, double rho_el, double m_eff) {
  return 2.0 * beta / (3.0 * std::pow(rho_el / m_eff, 0.4));
}

}  // namespace pipeflow::dem
