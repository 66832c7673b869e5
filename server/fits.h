#pragma once
// The paper's laws fitted to measured points (issue 4's analyses), with Eigen's Levenberg-Marquardt:
// weighted least squares, parameter uncertainties from the covariance at the optimum, and R².
// Pure numerics: no store, no service.
#include <Eigen/Core>

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace pipeflow::fits {

class FitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One measured point: the independent variables, the value and its standard error (0: unknown).
struct Observation {
  std::vector<double> x;
  double y = 0;
  double sigma = 0;
};

struct Fit {
  std::vector<std::string> names;
  Eigen::VectorXd parameters;
  Eigen::VectorXd standard_errors;
  double r_squared = 0;             // 1 - SS_res / SS_tot, unweighted
  double reduced_chi_squared = 0;   // of the weighted residuals, over n - p degrees of freedom
  std::size_t points = 0;
};

using Model = std::function<double(const std::vector<double>& x, const Eigen::VectorXd& parameters)>;

// Minimises sum ((y - model) / sigma)^2 from `start`. With every sigma given the uncertainties are those
// of the covariance (J^T W J)^-1; with none given (all 0) the points are weighted alike and the
// covariance is scaled by the residual variance. Throws FitError for fewer points than parameters, a
// mix of given and missing sigmas, or no convergence.
Fit fit_model(const Model& model, std::span<const Observation> points, const Eigen::VectorXd& start,
              std::vector<std::string> names);

// The constants the flux laws need, SI.
struct Grains {
  double diameter = 1.2e-3;  // d, m
  double density = 2650;     // rho_p, kg/m^3
  double gravity = 9.81;     // g, m/s^2
};

// sin(arctan(2 pi D / lambda)) = 2 pi D / sqrt(lambda^2 + (2 pi D)^2) (docs/physics.md §10.3).
double helix_x(double pipe_diameter, double wavelength);

// The laws themselves, which the fits below fit and the figures draw.
// Eqn 7, Q0 = A rho_p sqrt(g) (D - k d)^(5/2) [kg/s], D in m; 0 where D <= k d.
double beverloo_flux(double pipe_diameter, double A, double k, const Grains& grains);
// Eqns 9 and 10: Q/Q0 = 1 - B x, sigma/sigma0 = 1 - C x.
inline double helix_ratio(double x, double B) { return 1 - B * x; }
// Eqn 11, Q = A rho_p sqrt(g) (D - k d)^(5/2) [1 - B x(D, lambda)] [kg/s].
double helix_beverloo_flux(double pipe_diameter, double wavelength, double A, double k, double B, const Grains& grains);
// t0 = a0 Vf^-2 [s].
inline double jam_onset(double fill_fraction, double a0) { return a0 / (fill_fraction * fill_fraction); }

// Eqn 7, Q0 = A rho_p sqrt(g) (D - k d)^(5/2): points x = {D [m]}, y = Q0 [kg/s]. Parameters A, k.
Fit fit_beverloo(std::span<const Observation> points, const Grains& grains);
// Eqn 9 (and 10 for sigma/sigma0): y = 1 - B x(D, lambda); points x = {D, lambda} [m]. The parameter is
// named `parameter` (C for eqn 10).
Fit fit_helix_law(std::span<const Observation> points, const std::string& parameter = "B");
// Eqn 11, Q = A rho_p sqrt(g) (D - k d)^(5/2) [1 - B x(D, lambda)]: points x = {D, lambda}. A, k, B.
Fit fit_helix_beverloo(std::span<const Observation> points, const Grains& grains);
// t0 = a0 Vf^-2 (docs/physics.md §10.4): points x = {Vf}, y = t0 [s]. Parameter a0.
Fit fit_jam_onset(std::span<const Observation> points);

// The lognormal fitted to samples of the flux through z = 0 by maximum likelihood (the mean and
// standard deviation of the logarithms); samples <= 0 cannot come from it and are left out, counted.
struct Lognormal {
  double mu = 0, s = 0;        // of ln(sample)
  double mu_error = 0, s_error = 0;
  double mean = 0;             // exp(mu + s^2/2): Q0 of the paper
  double standard_deviation = 0;
  std::size_t used = 0, left_out = 0;
  double density(double value) const;
};
Lognormal fit_lognormal(std::span<const double> samples);

// Jamming over the seeds of one point (docs/physics.md §10.4): n_jam(t), the cumulative fraction jammed;
// t0, the first time it exceeds `threshold` (0.1 %); t50, when half have jammed; tau = t50 - t0.
struct Jamming {
  std::size_t runs = 0, jammed = 0;
  std::vector<double> times;      // the jam times in order
  std::vector<double> fractions;  // n_jam just after each
  std::optional<double> t0, t50, tau;
  double fraction_at(double time) const;
};
Jamming jamming_statistics(std::span<const std::optional<double>> jam_times, double threshold = 0.001);

}  // namespace pipeflow::fits
