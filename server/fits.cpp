#include "fits.h"

#include <Eigen/Cholesky>
#include <unsupported/Eigen/LevenbergMarquardt>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace pipeflow::fits {
namespace {

// The weighted residuals for Eigen's solver.
struct Residuals : Eigen::DenseFunctor<double> {
  Residuals(const Model& model, std::span<const Observation> points, bool weighted, Eigen::Index parameters)
      : Eigen::DenseFunctor<double>(static_cast<int>(parameters), static_cast<int>(points.size())),
        model(model), points(points), weighted(weighted) {}
  int operator()(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double value = model(points[i].x, p);
      r[static_cast<Eigen::Index>(i)] = (points[i].y - value) / (weighted ? points[i].sigma : 1.0);
    }
    return 0;
  }
  const Model& model;
  std::span<const Observation> points;
  bool weighted;
};

}  // namespace

Fit fit_model(const Model& model, std::span<const Observation> points, const Eigen::VectorXd& start,
              std::vector<std::string> names) {
  const auto n = static_cast<Eigen::Index>(points.size()), p = start.size();
  if (n <= p) throw FitError("fitting " + std::to_string(p) + " parameters needs more than " + std::to_string(p) +
                             " points; there are " + std::to_string(n));
  const auto given = std::count_if(points.begin(), points.end(), [](const Observation& o) { return o.sigma > 0; });
  if (given != 0 && given != n) throw FitError("give a standard error for every point or for none");
  const bool weighted = given == n;

  Residuals residuals(model, points, weighted, p);
  Eigen::NumericalDiff<Residuals> differentiated(residuals);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals>> solver(differentiated);
  Eigen::VectorXd parameters = start;
  const auto status = solver.minimize(parameters);
  if (status == Eigen::LevenbergMarquardtSpace::ImproperInputParameters ||
      status == Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation || !parameters.allFinite())
    throw FitError("the fit did not converge");

  Eigen::VectorXd r(n);
  residuals(parameters, r);
  Eigen::MatrixXd jacobian(n, p);
  differentiated.df(parameters, jacobian);
  const double chi_squared = r.squaredNorm();
  const double reduced = chi_squared / static_cast<double>(n - p);
  const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
  Eigen::MatrixXd covariance = normal.ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  if (!weighted) covariance *= reduced;

  // R² of the unweighted residuals: r holds them divided by sigma when weighted.
  double mean = 0;
  for (const Observation& o : points) mean += o.y;
  mean /= static_cast<double>(n);
  double total = 0, residual = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Observation& o = points[static_cast<std::size_t>(i)];
    total += (o.y - mean) * (o.y - mean);
    residual += std::pow(r[i] * (weighted ? o.sigma : 1.0), 2);
  }
  Fit fit;
  fit.names = std::move(names);
  fit.parameters = parameters;
  fit.standard_errors = covariance.diagonal().cwiseMax(0).cwiseSqrt();
  fit.r_squared = total > 0 ? 1 - residual / total : 1;
  fit.reduced_chi_squared = reduced;
  fit.points = points.size();
  return fit;
}

double helix_x(double pipe_diameter, double wavelength) {
  const double circumference = 2 * std::numbers::pi * pipe_diameter;
  return circumference / std::hypot(wavelength, circumference);
}

double beverloo_flux(double pipe_diameter, double A, double k, const Grains& grains) {
  const double gap = pipe_diameter - k * grains.diameter;
  return gap > 0 ? A * grains.density * std::sqrt(grains.gravity) * std::pow(gap, 2.5) : 0;
}

double helix_beverloo_flux(double pipe_diameter, double wavelength, double A, double k, double B, const Grains& grains) {
  return beverloo_flux(pipe_diameter, A, k, grains) * helix_ratio(helix_x(pipe_diameter, wavelength), B);
}

Fit fit_beverloo(std::span<const Observation> points, const Grains& grains) {
  return fit_model([&](const std::vector<double>& x, const Eigen::VectorXd& p) { return beverloo_flux(x[0], p[0], p[1], grains); },
                   points, Eigen::Vector2d(1.0, 0.5), {"A", "k"});
}

Fit fit_helix_law(std::span<const Observation> points, const std::string& parameter) {
  return fit_model([](const std::vector<double>& x, const Eigen::VectorXd& p) { return helix_ratio(helix_x(x[0], x[1]), p[0]); },
                   points, Eigen::VectorXd::Constant(1, 0.5), {parameter});
}

Fit fit_helix_beverloo(std::span<const Observation> points, const Grains& grains) {
  return fit_model(
      [&](const std::vector<double>& x, const Eigen::VectorXd& p) {
        return helix_beverloo_flux(x[0], x[1], p[0], p[1], p[2], grains);
      },
      points, Eigen::Vector3d(2.0, 0.8, 0.8), {"A", "k", "B"});
}

Fit fit_jam_onset(std::span<const Observation> points) {
  return fit_model([](const std::vector<double>& x, const Eigen::VectorXd& p) { return jam_onset(x[0], p[0]); },
                   points, Eigen::VectorXd::Constant(1, 0.01), {"a0"});
}

double Lognormal::density(double value) const {
  if (value <= 0 || s <= 0) return 0;
  const double z = (std::log(value) - mu) / s;
  return std::exp(-0.5 * z * z) / (value * s * std::sqrt(2 * std::numbers::pi));
}

Lognormal fit_lognormal(std::span<const double> samples) {
  Lognormal fit;
  double sum = 0, squares = 0;
  for (const double sample : samples) {
    if (!(sample > 0)) {
      ++fit.left_out;
      continue;
    }
    const double l = std::log(sample);
    sum += l;
    squares += l * l;
    ++fit.used;
  }
  if (fit.used < 2) throw FitError("a lognormal needs at least two positive samples; there are " +
                                   std::to_string(fit.used));
  const double n = static_cast<double>(fit.used);
  fit.mu = sum / n;
  fit.s = std::sqrt(std::max(0.0, squares / n - fit.mu * fit.mu));  // the maximum-likelihood estimate
  fit.mu_error = fit.s / std::sqrt(n);
  fit.s_error = fit.s / std::sqrt(2 * n);
  fit.mean = std::exp(fit.mu + 0.5 * fit.s * fit.s);
  fit.standard_deviation = fit.mean * std::sqrt(std::expm1(fit.s * fit.s));
  return fit;
}

double Jamming::fraction_at(double time) const {
  const auto after = std::upper_bound(times.begin(), times.end(), time);
  return after == times.begin() ? 0 : fractions[static_cast<std::size_t>(after - times.begin()) - 1];
}

Jamming jamming_statistics(std::span<const std::optional<double>> jam_times, double threshold) {
  Jamming jamming;
  jamming.runs = jam_times.size();
  for (const auto& time : jam_times)
    if (time) jamming.times.push_back(*time);
  std::sort(jamming.times.begin(), jamming.times.end());
  jamming.jammed = jamming.times.size();
  for (std::size_t i = 0; i < jamming.times.size(); ++i) {
    const double fraction = static_cast<double>(i + 1) / static_cast<double>(jamming.runs);
    jamming.fractions.push_back(fraction);
    if (!jamming.t0 && fraction > threshold) jamming.t0 = jamming.times[i];
    if (!jamming.t50 && fraction >= 0.5) jamming.t50 = jamming.times[i];
  }
  if (jamming.t0 && jamming.t50) jamming.tau = *jamming.t50 - *jamming.t0;
  return jamming;
}

}  // namespace pipeflow::fits
