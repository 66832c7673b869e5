#include "study_fits.h"

#include <cmath>
#include <functional>

#include "scene_preparation.h"

namespace pipeflow::server {
namespace {

using fits::Observation;

v1::FitResult to_message(const std::string& law, const fits::Fit& fit, const std::vector<std::optional<double>>& paper,
                         std::optional<double> paper_r_squared) {
  v1::FitResult result;
  result.set_law(law);
  for (Eigen::Index i = 0; i < fit.parameters.size(); ++i) {
    v1::FittedParameter& p = *result.add_parameters();
    p.set_name(fit.names[static_cast<std::size_t>(i)]);
    p.set_value(fit.parameters[i]);
    p.set_standard_error(fit.standard_errors[i]);
    if (paper[static_cast<std::size_t>(i)]) p.set_paper(*paper[static_cast<std::size_t>(i)]);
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

// The smooth row of the same pipe diameter: the reference Q0, sigma0 of a textured row.
const StudyPoint& smooth_reference(std::span<const StudyPoint> points, const StudyPoint& textured) {
  for (const StudyPoint& point : points)
    if (point.smooth && point.row->succeeded() > 0 &&
        std::abs(point.pipe_diameter - textured.pipe_diameter) <= 1e-9 * textured.pipe_diameter)
      return point;
  throw fits::FitError("the helix law needs a smooth pipe of the same diameter as " + textured.label +
                       " for Q0 and sigma0: give the sweep a smooth point, texture \"{}\"");
}

// a/b with the standard errors combined in quadrature.
v1::Estimate ratio(const v1::Estimate& a, const v1::Estimate& b) {
  v1::Estimate r;
  r.set_mean(a.mean() / b.mean());
  r.set_standard_error(std::abs(r.mean()) * std::hypot(a.standard_error() / a.mean(), b.standard_error() / b.mean()));
  return r;
}

std::vector<double> diameter(const StudyPoint& p) { return {p.pipe_diameter}; }
std::vector<double> diameter_and_wavelength(const StudyPoint& p) { return {p.pipe_diameter, *p.helix_wavelength}; }
bool is_smooth(const StudyPoint& p) { return p.smooth; }
bool has_helix(const StudyPoint& p) { return p.helix_wavelength.has_value(); }

std::vector<v1::FitResult> fit_jamming(std::span<const StudyPoint> points) {
  v1::FitResult per_row;
  per_row.set_law("n_jam(t) per row: t0 (> 0.1 % jammed), t50, tau = t50 - t0");
  std::vector<Observation> onsets;
  for (const StudyPoint& point : points) {
    const fits::Jamming jamming = fits::jamming_statistics(point.jam_times);
    const auto add = [&](const std::string& name, std::optional<double> value, std::optional<double> paper) {
      if (!value) return;
      v1::FittedParameter& p = *per_row.add_parameters();
      p.set_name(name + " [" + point.label + "]");
      p.set_value(*value);
      if (paper) p.set_paper(*paper);
    };
    // PHYSICS.md §10.4: t0 = 0.012 s / Vf^2 and tau = 1.6 s.
    const double paper_t0 = point.fill_fraction > 0 ? 0.012 / (point.fill_fraction * point.fill_fraction) : 0;
    add("t0", jamming.t0, paper_t0 > 0 ? std::optional(paper_t0) : std::nullopt);
    add("t50", jamming.t50, std::nullopt);
    add("tau", jamming.tau, 1.6);
    if (jamming.t0 && point.fill_fraction > 0) onsets.push_back({{point.fill_fraction}, *jamming.t0, 0});
  }
  per_row.set_points(static_cast<std::uint32_t>(points.size()));
  std::vector<v1::FitResult> results{per_row};
  if (onsets.size() >= 2) {
    results.push_back(to_message("t0 = a0 Vf^-2", fits::fit_jam_onset(onsets), {0.012}, 0.98));
  }
  return results;
}

std::vector<v1::FitResult> fit_lognormals(std::span<const StudyPoint> points) {
  v1::FitResult result;
  result.set_law("f(mdot0) lognormal per row: mean Q0 = exp(mu + s^2/2), sigma");
  for (const StudyPoint& point : points) {
    const fits::Lognormal f = fits::fit_lognormal(point.flux_z0_samples);
    const auto add = [&](const std::string& name, double value, double error) {
      v1::FittedParameter& p = *result.add_parameters();
      p.set_name(name + " [" + point.label + "]");
      p.set_value(value);
      p.set_standard_error(error);
    };
    // The mean's error from those of mu and s: d mean = mean (d mu + s d s). They treat the samples as
    // independent; successive samples of one run are correlated, so the true errors are larger.
    add("Q0", f.mean, f.mean * std::hypot(f.mu_error, f.s * f.s_error));
    add("sigma", f.standard_deviation, 0);
    add("mu", f.mu, f.mu_error);
    add("s", f.s, f.s_error);
    add("samples used", static_cast<double>(f.used), 0);
    add("samples left out (<= 0)", static_cast<double>(f.left_out), 0);
  }
  result.set_points(static_cast<std::uint32_t>(points.size()));
  return {result};
}

// Fig. 13 (PHYSICS.md §10.5): <v_z> and Q for the helix and random beads; rings and line block or
// form plugs, without numbers.
std::vector<v1::FitResult> compare_textures(std::span<const StudyPoint> points) {
  v1::FitResult result;
  result.set_law("textures at Df 2.5, Vf 0.15, lambda 23 mm (Fig. 13): <v_z>, Q, sigma(mdot0), jammed");
  for (const StudyPoint& point : points) {
    const std::string row = " [" + point.texture + (point.label.empty() ? "" : ", " + point.label) + "]";
    const auto add = [&](const std::string& name, const v1::Estimate& value, std::optional<double> paper) {
      v1::FittedParameter& p = *result.add_parameters();
      p.set_name(name + row);
      p.set_value(value.mean());
      p.set_standard_error(value.standard_error());
      if (paper) p.set_paper(*paper);
    };
    const bool helix = point.texture == "helix", random = point.texture == "random";
    add("<v_z>", point.row->mean_axial_velocity(),
        helix ? std::optional(0.71) : random ? std::optional(0.39) : std::nullopt);
    add("Q", point.row->mass_flux(), helix ? std::optional(2.0e-3) : random ? std::optional(1.1e-3) : std::nullopt);
    add("sigma(mdot0)", point.row->mass_flux_z0_sigma(), std::nullopt);
    v1::Estimate jammed;
    jammed.set_mean(point.row->jammed_fraction());
    add("jammed fraction", jammed, std::nullopt);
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
  point.pipe_diameter = worker::nominal_pipe_diameter(resolved);
  point.smooth = resolved.texture().kind_case() == v1::Texture::KIND_NOT_SET;
  if (!point.smooth)
    point.texture = v1::Texture::descriptor()->FindFieldByNumber(resolved.texture().kind_case())->name();
  if (resolved.texture().has_helix()) point.helix_wavelength = resolved.texture().helix().wavelength();
  if (resolved.particles().has_fill_fraction()) point.fill_fraction = resolved.particles().fill_fraction();
  point.grains = {resolved.particles().diameter(), resolved.particles().density(), resolved.run().gravity()};
  return point;
}

std::vector<v1::FitResult> fit_study(v1::StudyFit fit, std::span<const StudyPoint> points) {
  if (points.empty()) throw fits::FitError("the study has no rows");
  const fits::Grains& grains = points.front().grains;
  const auto mass_flux = [](const StudyPoint& p) { return p.row->mass_flux(); };
  switch (fit) {
    case v1::BEVERLOO: {
      const auto observed = observations(points, "a smooth pipe", is_smooth, diameter, mass_flux);
      return {to_message("Q0 = A rho_p sqrt(g) (D - k d)^(5/2)", fits::fit_beverloo(observed, grains), {1.09, 0.59},
                         0.998)};
    }
    case v1::HELIX: {
      const auto flux_ratio = [&](const StudyPoint& p) {
        return ratio(p.row->mass_flux(), smooth_reference(points, p).row->mass_flux());
      };
      const auto sigma_ratio = [&](const StudyPoint& p) {
        return ratio(p.row->mass_flux_z0_sigma(), smooth_reference(points, p).row->mass_flux_z0_sigma());
      };
      const fits::Fit b = fits::fit_helix_law(observations(points, "a pipe with a helix", has_helix, diameter_and_wavelength, flux_ratio));
      fits::Fit c = fits::fit_helix_law(observations(points, "a pipe with a helix", has_helix, diameter_and_wavelength, sigma_ratio));
      c.names = {"C"};
      return {to_message("Q/Q0 = 1 - B x(D, lambda)", b, {0.75}, std::nullopt),
              to_message("sigma/sigma0 = 1 - C x(D, lambda)", c, {0.9}, 0.983)};
    }
    case v1::HELIX_BEVERLOO: {
      const auto observed = observations(points, "a pipe with a helix", has_helix, diameter_and_wavelength, mass_flux);
      return {to_message("Q = A rho_p sqrt(g) (D - k d)^(5/2) (1 - B x(D, lambda))",
                         fits::fit_helix_beverloo(observed, grains), {4.2, 1.13, 1.05}, 0.976)};
    }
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
