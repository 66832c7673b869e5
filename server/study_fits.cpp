#include "study_fits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <tuple>

#include "scene/scene_defaults.h"
#include "scene/scene_preparation.h"

namespace pipeflow::server {
namespace {

using fits::Observation;

v1::FitResult to_message(const std::string& law, const fits::Fit& fit, const Eigen::VectorXd& paper,
                         std::optional<double> paper_r_squared) {
  v1::FitResult result;
  result.set_law(law);
  for (Eigen::Index i = 0; i < fit.parameters.size(); ++i) {
    v1::FittedParameter& p = *result.add_parameters();
    p.set_name(fit.names[static_cast<std::size_t>(i)]);
    p.set_value(fit.parameters[i]);
    p.set_standard_error(fit.standard_errors[i]);
    p.set_paper(paper[i]);
  }
  result.set_r_squared(fit.r_squared);
  if (paper_r_squared) result.set_paper_r_squared(*paper_r_squared);
  result.set_reduced_chi_squared(fit.reduced_chi_squared);
  result.set_points(static_cast<std::uint32_t>(fit.points));
  return result;
}

// Rows' standard errors weight the fit only when every row has one (two runs or more).
void drop_partial_errors(std::vector<Observation>& points) {
  for (const Observation& p : points)
    if (!(p.sigma > 0)) {
      for (Observation& q : points) q.sigma = 0;
      return;
    }
}

// The rows `take` selects (described by `needed`, for the error when there is none).
std::vector<Observation> observations(std::span<const StudyPoint> points, const std::string& needed,
                                      const std::function<bool(const StudyPoint&)>& take,
                                      const std::function<std::vector<double>(const StudyPoint&)>& x,
                                      const std::function<v1::Estimate(const StudyPoint&)>& y) {
  std::vector<Observation> result;
  for (const StudyPoint& point : points) {
    if (point.row->succeeded() == 0 || !take(point)) continue;
    const v1::Estimate estimate = y(point);
    result.push_back({x(point), estimate.mean(), estimate.standard_error()});
  }
  if (result.empty()) throw fits::FitError("no row with succeeded runs is " + needed);
  drop_partial_errors(result);
  return result;
}

bool same_diameter(double a, double b) { return std::abs(a - b) <= 1e-9 * b; }

// The smooth row of the same pipe diameter: the reference Q0, sigma0 of a textured row.
const StudyPoint& smooth_reference(std::span<const StudyPoint> points, const StudyPoint& textured) {
  for (const StudyPoint& point : points)
    if (point.smooth && point.row->succeeded() > 0 && same_diameter(point.pipe_diameter, textured.pipe_diameter))
      return point;
  throw fits::FitError("the helix law needs a smooth pipe of the same diameter as " + textured.label +
                       " for Q0 and sigma0: give the sweep a smooth point, texture \"{}\"");
}

// a/b with the standard errors combined in quadrature (written so that a = 0, a helix row whose runs
// all jammed, keeps b's share of the error instead of 0/0).
v1::Estimate ratio(const v1::Estimate& a, const v1::Estimate& b) {
  v1::Estimate r;
  r.set_mean(a.mean() / b.mean());
  r.set_standard_error(std::hypot(a.standard_error() / b.mean(), a.mean() * b.standard_error() / (b.mean() * b.mean())));
  return r;
}

// ---------------------------------------------------------------------------------------------------
// Figures

v1::Figure figure(const std::string& title, const std::string& x_axis, const std::string& y_axis) {
  v1::Figure f;
  f.set_title(title);
  f.set_x_axis(x_axis);
  f.set_y_axis(y_axis);
  return f;
}

// A law along the axis it is drawn on, with the fit's (or the paper's) parameters.
using DrawnLaw = std::function<double(double x, const Eigen::VectorXd& parameters)>;

// y(x) at 201 points evenly spaced along the axis (geometrically on a log axis) over [low, high] and 5 %
// of that beyond each end, so that the curve reaches past the outermost points.
v1::FigureSeries curve(const std::string& label, double low, double high, bool log_axis,
                       const std::function<double(double)>& y) {
  constexpr int kSteps = 200;
  const auto along = [&](double x) { return log_axis ? std::log(x) : x; };
  const double range = along(high) - along(low);
  const double margin = 0.05 * (range > 0 ? range : std::abs(along(low)));
  const double first = along(low) - margin, last = along(high) + margin;
  v1::FigureSeries series;
  series.set_label(label);
  series.set_curve(true);
  for (int i = 0; i <= kSteps; ++i) {
    const double u = first + (last - first) * i / kSteps;
    const double x = log_axis ? std::exp(u) : u;
    series.add_x(x);
    series.add_y(y(x));
  }
  return series;
}

// To three significant digits, for legends and titles: 4.2, 0.0126, 23.1.
std::string three_digits(double value) {
  std::ostringstream text;
  text.precision(3);
  text << value;
  return text.str();
}

// A value with its standard error, both to the error's second significant digit: "1.45 ± 0.17",
// "0.0126 ± 0.0013"; to three digits where it has none (a value of the paper) or where that would
// take more than 6 decimals.
std::string with_error(double value, double error) {
  if (!(error > 0) || !std::isfinite(error)) return three_digits(value);
  const int decimals = std::max(0, 1 - static_cast<int>(std::floor(std::log10(error))));
  if (decimals > 6) return three_digits(value) + " ± " + three_digits(error);
  char text[64];
  std::snprintf(text, sizeof text, "%.*f ± %.*f", decimals, value, decimals, error);
  return text;
}

// "fit: A = 1.45 ± 0.17, k = 1.05 ± 0.25", "paper: A = 1.09, k = 0.59" (no errors: empty).
std::string with_values(const std::string& label, const std::vector<std::string>& names, const Eigen::VectorXd& values,
                        const Eigen::VectorXd& errors) {
  std::string text = label;
  for (Eigen::Index i = 0; i < values.size(); ++i)
    text += (i == 0 ? ": " : ", ") + names[static_cast<std::size_t>(i)] + " = " +
            with_error(values[i], i < errors.size() ? errors[i] : 0);
  return text;
}

// Adds the observed points at x_of(point), with their standard errors where they have them, and the
// fitted law and the paper's over their range; `group` ("λ = 25 mm") tells apart those of one figure,
// in the points' label (the curves share their colour).
void add_points_and_laws(v1::Figure& figure, std::span<const Observation> points,
                         const std::function<double(const Observation&)>& x_of, const DrawnLaw& law,
                         const fits::Fit& fit, const Eigen::VectorXd& paper, const std::string& group = "") {
  v1::FigureSeries& observed = *figure.add_series();
  observed.set_label(group.empty() ? "observed" : "observed, " + group);
  observed.set_group(group);
  double low = std::numeric_limits<double>::infinity(), high = -low;
  for (const Observation& point : points) {
    const double x = x_of(point);
    low = std::min(low, x);
    high = std::max(high, x);
    observed.add_x(x);
    observed.add_y(point.y);
    if (point.sigma > 0) observed.add_y_error(point.sigma);  // every point has one or none (drop_partial_errors)
  }
  const Eigen::VectorXd no_errors;
  for (const auto& [label, parameters, errors] : {std::tuple{"fit", &fit.parameters, &fit.standard_errors},
                                                  std::tuple{"paper", &paper, &no_errors}}) {
    v1::FigureSeries& drawn = *figure.add_series() = curve(with_values(label, fit.names, *parameters, *errors), low, high,
                                                           figure.log_x(), [&](double x) { return law(x, *parameters); });
    drawn.set_group(group);
  }
}

double millimetres(double metres) { return 1e3 * metres; }
double from_millimetres(double millimetres) { return 1e-3 * millimetres; }

std::string in_millimetres(double metres) { return three_digits(millimetres(metres)) + " mm"; }

// A row's values for a legend, with the paper's symbols for the usual axes: "Vf = 0.15".
std::string legend_label(const StudyPoint& point) {
  std::string label;
  for (const v1::AxisValue& value : point.row->point_values()) {
    const std::string& path = value.path();
    const std::string name = path == "particles.fill_fraction" ? "Vf" : path == "pipe.diameter_ratio" ? "Df" : path;
    label += (label.empty() ? "" : ", ") + name + " = " + value.value();
  }
  return label;
}

// The positive samples as a probability density: bin centres, count / (n width) and its Poisson error,
// over Freedman-Diaconis bins (their width 2 IQR n^-1/3 suits long-tailed samples), 5 to 50 of them,
// even in the value or, for a log axis, in its logarithm (centres then geometric).
v1::FigureSeries density_histogram(const std::string& label, std::span<const double> samples, bool log_bins) {
  std::vector<double> binned;  // the values or their logarithms
  for (const double v : samples)
    if (v > 0) binned.push_back(log_bins ? std::log(v) : v);
  std::sort(binned.begin(), binned.end());
  const auto n = binned.size();
  const double low = binned.front(), high = binned.back();
  const double iqr = binned[3 * n / 4] - binned[n / 4];
  const double fd_width = 2 * iqr / std::cbrt(static_cast<double>(n));
  const double bins_wanted = fd_width > 0 ? std::ceil((high - low) / fd_width) : std::sqrt(static_cast<double>(n));
  const auto bins = static_cast<std::size_t>(std::clamp(bins_wanted, 5.0, 50.0));
  const double step = (high > low ? high - low : std::max(std::abs(low), 1.0)) / static_cast<double>(bins);
  std::vector<std::size_t> counts(bins);
  for (const double v : binned) ++counts[std::min(bins - 1, static_cast<std::size_t>((v - low) / step))];
  const auto value = [&](double u) { return log_bins ? std::exp(u) : u; };
  v1::FigureSeries series;
  series.set_label(label);
  for (std::size_t i = 0; i < bins; ++i) {
    const double from = low + static_cast<double>(i) * step;
    const double norm = static_cast<double>(n) * (value(from + step) - value(from));
    series.add_x(value(from + 0.5 * step));
    series.add_y(static_cast<double>(counts[i]) / norm);
    series.add_y_error(std::sqrt(static_cast<double>(counts[i])) / norm);
  }
  return series;
}

// n_jam(t) as a step line from t = 0: 0 until the first jam, then up by 1/runs at each.
// n_jam(t) as a step line from (0, 0) to the end of the runs, `end`.
v1::FigureSeries jam_steps(const std::string& label, const fits::Jamming& jamming, double end) {
  v1::FigureSeries series;
  series.set_label(label);
  series.set_curve(true);
  series.add_x(0);
  series.add_y(0);
  double before = 0;
  for (std::size_t i = 0; i < jamming.times.size(); ++i) {
    series.add_x(jamming.times[i]);
    series.add_y(before);
    series.add_x(jamming.times[i]);
    series.add_y(jamming.fractions[i]);
    before = jamming.fractions[i];
  }
  if (end > series.x(series.x_size() - 1)) {
    series.add_x(end);
    series.add_y(before);
  }
  return series;
}

// ---------------------------------------------------------------------------------------------------
// The fits

std::vector<double> diameter(const StudyPoint& p) { return {p.pipe_diameter}; }
std::vector<double> diameter_and_wavelength(const StudyPoint& p) { return {p.pipe_diameter, *p.helix_wavelength}; }
v1::Estimate mass_flux(const StudyPoint& p) { return p.row->mass_flux(); }
bool is_smooth(const StudyPoint& p) { return p.smooth; }
bool has_helix(const StudyPoint& p) { return p.helix_wavelength.has_value(); }

// Eqns 9 and 10, each with its figure: against 1/lambda when the rows share one pipe diameter (Fig. 10b),
// on a log axis when it spans a decade; else against x(D, lambda), where the law is a line.
std::vector<v1::FitResult> fit_helix_laws(std::span<const StudyPoint> points) {
  // A helix row's estimate over that of the smooth row of its diameter.
  const auto relative_to_smooth = [&](const v1::Estimate& (v1::StudyRow::*estimate)() const) {
    return [&points, estimate](const StudyPoint& p) {
      return ratio((p.row->*estimate)(), (smooth_reference(points, p).row->*estimate)());
    };
  };
  const auto helix_rows = [&](const v1::Estimate& (v1::StudyRow::*estimate)() const) {
    return observations(points, "a pipe with a helix", has_helix, diameter_and_wavelength, relative_to_smooth(estimate));
  };
  const auto q = helix_rows(&v1::StudyRow::mass_flux);
  const auto sigma = helix_rows(&v1::StudyRow::mass_flux_z0_sigma);
  const fits::Fit b = fits::fit_helix_law(q, "B");
  const fits::Fit c = fits::fit_helix_law(sigma, "C");

  const double pipe_diameter = q.front().x[0];
  const bool one_diameter =
      std::all_of(q.begin(), q.end(), [&](const Observation& o) { return same_diameter(o.x[0], pipe_diameter); });
  const auto [shortest, longest] = std::minmax_element(q.begin(), q.end(), [](const Observation& a, const Observation& b) {
    return a.x[1] < b.x[1];
  });
  const bool log_x = one_diameter && longest->x[1] >= 10 * shortest->x[1];
  const auto x_of = [&](const Observation& o) { return one_diameter ? 1 / o.x[1] : fits::helix_x(o.x[0], o.x[1]); };
  const DrawnLaw law = [&](double x, const Eigen::VectorXd& p) {
    return fits::helix_ratio(one_diameter ? fits::helix_x(pipe_diameter, 1 / x) : x, p[0]);
  };
  const auto with_figure = [&](const std::string& law_fitted, const fits::Fit& fit, double paper,
                               std::optional<double> paper_r_squared, const std::vector<Observation>& observed,
                               const std::string& title, const std::string& y_axis) {
    const Eigen::VectorXd paper_parameters = Eigen::VectorXd::Constant(1, paper);
    v1::FitResult result = to_message(law_fitted, fit, paper_parameters, paper_r_squared);
    v1::Figure& f = *result.mutable_figure();
    f = figure(title + (one_diameter ? ", D = " + in_millimetres(pipe_diameter) : ""),
               one_diameter ? "1/λ [1/m]" : "x = 2πD/√(λ² + (2πD)²)", y_axis);
    f.set_log_x(log_x);
    add_points_and_laws(f, observed, x_of, law, fit, paper_parameters);
    return result;
  };
  return {with_figure("Q/Q0 = 1 - B x(D, lambda)", b, 0.75, std::nullopt, q, "Q/Q₀ = 1 − B x (eqn 9)", "Q/Q₀"),
          with_figure("sigma/sigma0 = 1 - C x(D, lambda)", c, 0.9, 0.983, sigma, "σ/σ₀ = 1 − C x (eqn 10)", "σ/σ₀")};
}

// Eqn 7, drawn as Q0 against D as in Fig. 2b.
v1::FitResult fit_beverloo_law(std::span<const StudyPoint> points, const fits::Grains& grains) {
  const auto observed = observations(points, "a smooth pipe", is_smooth, diameter, mass_flux);
  const fits::Fit fit = fits::fit_beverloo(observed, grains);
  const Eigen::Vector2d paper(1.09, 0.59);
  v1::FitResult result = to_message("Q0 = A rho_p sqrt(g) (D - k d)^(5/2)", fit, paper, 0.998);
  *result.mutable_figure() = figure("Q₀(D): Beverloo's law (eqn 7)", "D [mm]", "Q₀ [kg/s]");
  add_points_and_laws(
      *result.mutable_figure(), observed, [](const Observation& o) { return millimetres(o.x[0]); },
      [&](double d, const Eigen::VectorXd& p) { return fits::beverloo_flux(from_millimetres(d), p[0], p[1], grains); },
      fit, paper);
  return result;
}

// Eqn 11, drawn as Q against D with one group of points and curves per wavelength.
v1::FitResult fit_helix_beverloo_law(std::span<const StudyPoint> points, const fits::Grains& grains) {
  const auto observed = observations(points, "a pipe with a helix", has_helix, diameter_and_wavelength, mass_flux);
  const fits::Fit fit = fits::fit_helix_beverloo(observed, grains);
  const Eigen::Vector3d paper(4.2, 1.13, 1.05);
  v1::FitResult result = to_message("Q = A rho_p sqrt(g) (D - k d)^(5/2) (1 - B x(D, lambda))", fit, paper, 0.976);
  v1::Figure& f = *result.mutable_figure();
  f = figure("Q(D) with a helix (eqn 11)", "D [mm]", "Q [kg/s]");
  std::set<double> wavelengths;
  for (const Observation& o : observed) wavelengths.insert(o.x[1]);
  for (const double wavelength : wavelengths) {
    std::vector<Observation> group;
    std::copy_if(observed.begin(), observed.end(), std::back_inserter(group),
                 [&](const Observation& o) { return o.x[1] == wavelength; });
    add_points_and_laws(
        f, group, [](const Observation& o) { return millimetres(o.x[0]); },
        [&](double d, const Eigen::VectorXd& p) {
          return fits::helix_beverloo_flux(from_millimetres(d), wavelength, p[0], p[1], p[2], grains);
        },
        fit, paper, "λ = " + in_millimetres(wavelength));
  }
  return result;
}

// docs/physics.md §10.4: t0 = a0 Vf^-2 with a0 = 0.012 s, and tau = 1.6 s.
constexpr double kPaperA0 = 0.012;

// A value of one row as a FitResult parameter, "NAME [ROW]", with its error and the paper's value.
void add_row_parameter(v1::FitResult& result, const std::string& name, const std::string& row, double value,
                       double error = 0, std::optional<double> paper = std::nullopt) {
  v1::FittedParameter& p = *result.add_parameters();
  p.set_name(name + " [" + row + "]");
  p.set_value(value);
  p.set_standard_error(error);
  if (paper) p.set_paper(*paper);
}

std::vector<v1::FitResult> fit_jamming(std::span<const StudyPoint> points) {
  v1::FitResult per_row;
  per_row.set_law("n_jam(t) per row: t0 (> 0.1 % jammed), t50, tau = t50 - t0");
  std::vector<Observation> onsets;
  v1::Figure steps = figure("n_jam(t): the fraction of runs jammed by t", "t [s]", "n_jam");
  std::size_t runs = 0;
  for (const StudyPoint& point : points) {
    const fits::Jamming jamming = fits::jamming_statistics(point.jam_times);
    runs += jamming.runs;
    if (jamming.jammed > 0) *steps.add_series() = jam_steps(legend_label(point), jamming, point.run_duration);
    const auto add = [&](const std::string& name, std::optional<double> value, std::optional<double> paper) {
      if (value) add_row_parameter(per_row, name, point.label, *value, 0, paper);
    };
    add("t0", jamming.t0,
        point.fill_fraction > 0 ? std::optional(fits::jam_onset(point.fill_fraction, kPaperA0)) : std::nullopt);
    add("t50", jamming.t50, std::nullopt);
    add("tau", jamming.tau, 1.6);
    if (jamming.t0 && point.fill_fraction > 0) onsets.push_back({{point.fill_fraction}, *jamming.t0, 0});
  }
  if (steps.series_size() == 0)
    throw fits::FitError("no run jammed, of " + std::to_string(runs) +
                         ": run longer, or in a longer pipe, which has more places where a plug can form");
  per_row.set_points(static_cast<std::uint32_t>(points.size()));
  *per_row.mutable_figure() = std::move(steps);
  std::vector<v1::FitResult> results{per_row};
  if (onsets.size() >= 2) {
    const fits::Fit fit = fits::fit_jam_onset(onsets);
    const Eigen::VectorXd paper = Eigen::VectorXd::Constant(1, kPaperA0);
    v1::FitResult& onset = results.emplace_back(to_message("t0 = a0 Vf^-2", fit, paper, 0.98));
    *onset.mutable_figure() = figure("jam onset t₀ = a₀ Vf⁻²", "Vf", "t₀ [s]");
    add_points_and_laws(
        *onset.mutable_figure(), onsets, [](const Observation& o) { return o.x[0]; },
        [](double vf, const Eigen::VectorXd& p) { return fits::jam_onset(vf, p[0]); }, fit, paper);
  }
  return results;
}

std::vector<v1::FitResult> fit_lognormals(std::span<const StudyPoint> points) {
  v1::FitResult result;
  result.set_law("f(mdot0) lognormal per row: mean Q0 = exp(mu + s^2/2), sigma");
  std::vector<fits::Lognormal> lognormals;
  for (const StudyPoint& point : points) lognormals.push_back(fits::fit_lognormal(point.flux_z0_samples));
  // Rows of fluxes far apart show on log axes, where a lognormal is a parabola.
  const auto [smallest, largest] = std::minmax_element(
      lognormals.begin(), lognormals.end(), [](const fits::Lognormal& a, const fits::Lognormal& b) { return a.mean < b.mean; });
  const bool log_axes = largest->mean > 3 * smallest->mean;
  v1::Figure& densities = *result.mutable_figure();
  densities = figure("f(ṁ₀): the flux through z = 0 and its lognormal", "ṁ₀ [kg/s]", "f(ṁ₀) [1/(kg/s)]");
  densities.set_log_x(log_axes);
  densities.set_log_y(log_axes);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const StudyPoint& point = points[i];
    const fits::Lognormal& f = lognormals[i];
    const std::string row = legend_label(point);
    v1::FigureSeries histogram = density_histogram(row.empty() ? "ṁ₀ samples" : row, point.flux_z0_samples, log_axes);
    v1::FigureSeries density = curve("lognormal fit", histogram.x(0), histogram.x(histogram.x_size() - 1), log_axes,
                                     [&](double x) { return f.density(x); });
    histogram.set_group(row);
    density.set_group(row);
    *densities.add_series() = std::move(histogram);
    *densities.add_series() = std::move(density);
    // The mean's error from those of mu and s: d mean = mean (d mu + s d s). They treat the samples as
    // independent; successive samples of one run are correlated, so the true errors are larger.
    add_row_parameter(result, "Q0", point.label, f.mean, f.mean * std::hypot(f.mu_error, f.s * f.s_error));
    add_row_parameter(result, "sigma", point.label, f.standard_deviation);
    add_row_parameter(result, "mu", point.label, f.mu, f.mu_error);
    add_row_parameter(result, "s", point.label, f.s, f.s_error);
    add_row_parameter(result, "samples used", point.label, static_cast<double>(f.used));
    add_row_parameter(result, "samples left out (<= 0)", point.label, static_cast<double>(f.left_out));
  }
  result.set_points(static_cast<std::uint32_t>(points.size()));
  return {result};
}

// Fig. 13 (docs/physics.md §10.5): <v_z> and Q for the helix and random beads; rings and line block or
// form plugs, without numbers. They are of one pipe, fill and wavelength; a row of others has none.
constexpr double kFigure13DiameterRatio = 2.5, kFigure13FillFraction = 0.15, kFigure13Wavelength = 0.023;

// "helix, lambda 23 mm", then the row's values of its axes other than the texture.
std::string texture_row_name(const StudyPoint& point) {
  std::ostringstream name;
  name << point.texture;
  if (point.texture_wavelength) name << ", lambda " << three_digits(*point.texture_wavelength * 1e3) << " mm";
  for (const v1::AxisValue& value : point.row->point_values())
    if (value.path() != "texture" && value.path().rfind("texture.", 0) != 0)
      name << ", " << value.path() << "=" << value.value();
  return name.str();
}

// How a row's scene differs from Fig. 13's ("Df 3.5, lambda 25 mm"); empty when it does not.
std::string differences_from_figure13(const StudyPoint& point) {
  const auto differs = [](double value, double paper) { return std::abs(value - paper) > 1e-6 * paper; };
  std::ostringstream differences;
  const auto add = [&differences](const std::string& text) {
    differences << (differences.tellp() > 0 ? ", " : "") << text;
  };
  if (const double df = point.pipe_diameter / point.grains.diameter; differs(df, kFigure13DiameterRatio))
    add("Df " + three_digits(df));
  if (point.fill_fraction == 0)
    add("a particle count rather than Vf");
  else if (differs(point.fill_fraction, kFigure13FillFraction))
    add("Vf " + three_digits(point.fill_fraction));
  if (point.texture_wavelength && differs(*point.texture_wavelength, kFigure13Wavelength))
    add("lambda " + three_digits(*point.texture_wavelength * 1e3) + " mm");
  return differences.str();
}

std::vector<v1::FitResult> compare_textures(std::span<const StudyPoint> points) {
  v1::FitResult result;
  result.set_law("the paper's Fig. 13 values, of Df 2.5, Vf 0.15, lambda 23 mm, beside each row: <v_z>, Q, "
                 "sigma(mdot0), jammed fraction");
  for (const StudyPoint& point : points) {
    const std::string row = texture_row_name(point);
    const std::string differences = differences_from_figure13(point);
    if (!differences.empty())
      result.add_notes(row + ": " + differences + ", not Fig. 13's conditions: no paper values beside it");
    const auto add = [&](const std::string& name, const v1::Estimate& value, std::optional<double> paper) {
      add_row_parameter(result, name, row, value.mean(), value.standard_error(),
                        differences.empty() ? paper : std::nullopt);
    };
    // The paper's <v_z> and Q, for the two textures it gives them for.
    struct PaperValues {
      std::optional<double> axial_velocity, mass_flux;
    };
    const PaperValues paper = point.texture == "helix"    ? PaperValues{0.71, 2.0e-3}
                              : point.texture == "random" ? PaperValues{0.39, 1.1e-3}
                                                          : PaperValues{};
    add("<v_z>", point.row->mean_axial_velocity(), paper.axial_velocity);
    add("Q", point.row->mass_flux(), paper.mass_flux);
    add("sigma(mdot0)", point.row->mass_flux_z0_sigma(), std::nullopt);
    add_row_parameter(result, "jammed fraction", row, point.row->jammed_fraction());
  }
  result.set_points(static_cast<std::uint32_t>(points.size()));
  return {result};
}

}  // namespace

StudyPoint describe_point(const v1::StudyRow& row, const v1::Scene& resolved) {
  StudyPoint point;
  point.row = &row;
  for (const v1::AxisValue& value : row.point_values())
    point.label += (point.label.empty() ? "" : ", ") + value.path() + "=" + value.value();
  point.pipe_diameter = scene::nominal_pipe_diameter(resolved);
  point.smooth = resolved.texture().kind_case() == v1::Texture::KIND_NOT_SET;
  if (!point.smooth)
    point.texture = v1::Texture::descriptor()->FindFieldByNumber(resolved.texture().kind_case())->name();
  if (resolved.texture().has_helix()) point.helix_wavelength = resolved.texture().helix().wavelength();
  if (const v1::BeadTexture* beads = scene::selected_beads(resolved.texture()))
    point.texture_wavelength = beads->wavelength();
  if (resolved.particles().has_fill_fraction()) point.fill_fraction = resolved.particles().fill_fraction();
  point.run_duration = resolved.run().duration();
  point.grains = {resolved.particles().diameter(), resolved.particles().density(), resolved.run().gravity()};
  return point;
}

std::vector<v1::FitResult> fit_study(v1::StudyFit fit, std::span<const StudyPoint> points) {
  if (points.empty()) throw fits::FitError("the study has no rows");
  const fits::Grains& grains = points.front().grains;
  switch (fit) {
    case v1::BEVERLOO:
      return {fit_beverloo_law(points, grains)};
    case v1::HELIX:
      return fit_helix_laws(points);
    case v1::HELIX_BEVERLOO:
      return {fit_helix_beverloo_law(points, grains)};
    case v1::JAMMING:
      return fit_jamming(points);
    case v1::LOGNORMAL:
      return fit_lognormals(points);
    case v1::TEXTURES:
      return compare_textures(points);
    default:
      throw fits::FitError("no such fit");
  }
}

}  // namespace pipeflow::server
