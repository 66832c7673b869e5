// The study's fits: which rows each law takes and how their means and errors become its points.
#include "study_fits.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <regex>
#include <tuple>

#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace pipeflow::server {
namespace {

constexpr double kD = 1.2e-3;  // the paper's particle diameter, m

v1::Scene resolved(const std::string& text) {
  return scene::prepare_scene(scene::parse_scene(text, "test", false)).resolved;
}

v1::StudyRow row(double q, double q_error, double sigma, double sigma_error) {
  v1::StudyRow r;
  r.set_runs(3);
  r.set_succeeded(3);
  r.mutable_mass_flux()->set_mean(q);
  r.mutable_mass_flux()->set_standard_error(q_error);
  r.mutable_mass_flux_z0_sigma()->set_mean(sigma);
  r.mutable_mass_flux_z0_sigma()->set_standard_error(sigma_error);
  return r;
}

std::string scene(double diameter_ratio, const std::string& texture = "", double fill = 0.15) {
  return "particles { fill_fraction: " + std::to_string(fill) + " } pipe { diameter_ratio: " +
         std::to_string(diameter_ratio) + " length: 0.1 } run { duration: 0.01 } " + texture;
}

double beverloo(double df, double A, double k) {
  return A * 2650 * std::sqrt(9.81) * std::pow((df - k) * kD, 2.5);
}

const v1::FittedParameter& parameter(const v1::FitResult& fit, const std::string& name) {
  for (const auto& p : fit.parameters())
    if (p.name() == name) return p;
  throw std::runtime_error("no parameter " + name);
}

// The series of a figure whose label starts with `prefix` ("observed", "fit", "paper").
const v1::FigureSeries& series(const v1::Figure& figure, const std::string& prefix) {
  for (const auto& s : figure.series())
    if (s.label().starts_with(prefix)) return s;
  throw std::runtime_error("no series " + prefix);
}

// Every point of a curve lies on `law`, and the curve reaches past both ends of the observed points.
void expect_curve_on(const v1::FigureSeries& curve, const v1::FigureSeries& observed,
                     const std::function<double(double)>& law) {
  EXPECT_TRUE(curve.curve());
  ASSERT_EQ(curve.x_size(), curve.y_size());
  for (int i = 0; i < curve.x_size(); ++i) EXPECT_NEAR(curve.y(i), law(curve.x(i)), 1e-9 * std::abs(law(curve.x(i))));
  const auto [low, high] = std::minmax_element(observed.x().begin(), observed.x().end());
  EXPECT_LT(curve.x(0), *low);
  EXPECT_GT(curve.x(curve.x_size() - 1), *high);
}

TEST(StudyFits, BeverlooTakesTheSmoothRowsWithTheirScenesDiameters) {
  std::vector<v1::StudyRow> rows;
  std::vector<double> ratios{3.5, 4, 5, 6, 7};
  for (double df : ratios) rows.push_back(row(beverloo(df, 1.09, 0.59), 0.01 * beverloo(df, 1.09, 0.59), 1e-4, 1e-5));
  rows.push_back(row(1e-3, 1e-5, 1e-4, 1e-5));  // a helix row: not a Beverloo point
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < ratios.size(); ++i) points.push_back(describe_point(rows[i], resolved(scene(ratios[i]))));
  points.push_back(describe_point(rows.back(), resolved(scene(4, "texture { helix { wavelength: 0.025 } }"))));
  EXPECT_DOUBLE_EQ(points[0].pipe_diameter, 3.5 * kD);
  EXPECT_TRUE(points[0].smooth);
  EXPECT_EQ(points.back().helix_wavelength, 0.025);

  const auto fits = fit_study(v1::BEVERLOO, points);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_EQ(fits[0].points(), 5u);
  EXPECT_NEAR(parameter(fits[0], "A").value(), 1.09, 1e-6);
  EXPECT_NEAR(parameter(fits[0], "k").value(), 0.59, 1e-6);
  EXPECT_EQ(parameter(fits[0], "A").paper(), 1.09);
  EXPECT_NEAR(fits[0].r_squared(), 1, 1e-9);
}

TEST(StudyFits, BeverlooFigureShowsTheRowsAgainstDInMillimetresWithTheFittedAndThePapersLaw) {
  const std::vector<double> ratios{3.5, 4, 5, 6};
  std::vector<v1::StudyRow> rows;
  for (double df : ratios) rows.push_back(row(beverloo(df, 1.3, 0.8), 0.02 * beverloo(df, 1.3, 0.8), 1e-4, 1e-5));
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < ratios.size(); ++i) points.push_back(describe_point(rows[i], resolved(scene(ratios[i]))));
  const v1::FitResult fit = fit_study(v1::BEVERLOO, points).at(0);
  ASSERT_TRUE(fit.has_figure());
  const v1::Figure& figure = fit.figure();
  EXPECT_EQ(figure.x_axis(), "D [mm]");
  EXPECT_EQ(figure.y_axis(), "Q₀ [kg/s]");
  EXPECT_FALSE(figure.log_x());
  ASSERT_EQ(figure.series_size(), 3);
  const v1::FigureSeries& observed = series(figure, "observed");
  EXPECT_FALSE(observed.curve());
  ASSERT_EQ(observed.x_size(), 4);
  ASSERT_EQ(observed.y_error_size(), 4);
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(observed.x(i), ratios[static_cast<std::size_t>(i)] * kD * 1e3);
    EXPECT_DOUBLE_EQ(observed.y(i), rows[static_cast<std::size_t>(i)].mass_flux().mean());
    EXPECT_DOUBLE_EQ(observed.y_error(i), rows[static_cast<std::size_t>(i)].mass_flux().standard_error());
  }
  const double A = parameter(fit, "A").value(), k = parameter(fit, "k").value();
  EXPECT_NEAR(A, 1.3, 1e-4);
  const auto law = [](double A, double k) { return [=](double d_mm) { return beverloo(d_mm / (kD * 1e3), A, k); }; };
  expect_curve_on(series(figure, "fit"), observed, law(A, k));
  expect_curve_on(series(figure, "paper"), observed, law(1.09, 0.59));
  EXPECT_EQ(series(figure, "paper").label(), "paper: A = 1.09, k = 0.59");
  // The fit's legend gives each value with its standard error, both to the error's second digit: off by
  // at most half a unit of it, 5 % of the error.
  const std::string label = series(figure, "fit").label();
  std::smatch read;
  ASSERT_TRUE(std::regex_match(label, read, std::regex("fit: A = (\\S+) ± (\\S+), k = (\\S+) ± (\\S+)"))) << label;
  const double A_error = parameter(fit, "A").standard_error(), k_error = parameter(fit, "k").standard_error();
  ASSERT_GT(A_error, 0);
  EXPECT_NEAR(std::stod(read[1]), A, 0.06 * A_error);
  EXPECT_NEAR(std::stod(read[2]), A_error, 0.06 * A_error);
  EXPECT_NEAR(std::stod(read[3]), k, 0.06 * k_error);
  EXPECT_NEAR(std::stod(read[4]), k_error, 0.06 * k_error);
}

TEST(StudyFits, HelixLawDividesByTheSmoothRowOfTheSameDiameter) {
  const double q0 = 7.4e-3, sigma0 = 2.5e-4;
  std::vector<v1::StudyRow> rows{row(q0, 1e-5, sigma0, 1e-6)};
  std::vector<std::string> scenes{scene(3.5)};
  for (double lambda : {0.1, 0.05, 0.025, 0.0125}) {
    const double x = fits::helix_x(3.5 * kD, lambda);
    rows.push_back(row(q0 * (1 - 0.75 * x), 1e-5, sigma0 * (1 - 0.9 * x), 1e-6));
    scenes.push_back(scene(3.5, "texture { helix { wavelength: " + std::to_string(lambda) + " } }"));
  }
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < rows.size(); ++i) points.push_back(describe_point(rows[i], resolved(scenes[i])));
  const auto fits = fit_study(v1::HELIX, points);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_NEAR(parameter(fits[0], "B").value(), 0.75, 1e-6);
  EXPECT_NEAR(parameter(fits[1], "C").value(), 0.9, 1e-6);
  EXPECT_GT(parameter(fits[0], "B").standard_error(), 0);

  points.erase(points.begin());  // no smooth reference
  EXPECT_THROW(fit_study(v1::HELIX, points), fits::FitError);
  EXPECT_THROW(fit_study(v1::BEVERLOO, points), fits::FitError);  // no smooth rows at all
}

// Rows of smooth and helix pipes at each ratio Df: Q/Q0 = 1 - 0.75 x and sigma/sigma0 = 1 - 0.9 x.
std::vector<v1::StudyRow> helix_rows(const std::vector<double>& ratios, const std::vector<double>& wavelengths,
                                     std::vector<std::string>& scenes) {
  const double q0 = 7.4e-3, sigma0 = 2.5e-4;
  std::vector<v1::StudyRow> rows;
  for (double df : ratios) {
    rows.push_back(row(q0, 1e-5, sigma0, 1e-6));
    scenes.push_back(scene(df));
    for (double lambda : wavelengths) {
      const double x = fits::helix_x(df * kD, lambda);
      rows.push_back(row(q0 * (1 - 0.75 * x), 1e-5, sigma0 * (1 - 0.9 * x), 1e-6));
      scenes.push_back(scene(df, "texture { helix { wavelength: " + std::to_string(lambda) + " } }"));
    }
  }
  return rows;
}

TEST(StudyFits, HelixFiguresAgainstInverseWavelengthForOneDiameter) {
  std::vector<std::string> scenes;
  const std::vector<double> wavelengths{0.1, 0.05, 0.025, 0.0125, 0.00625};
  const auto rows = helix_rows({3.5}, wavelengths, scenes);
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < rows.size(); ++i) points.push_back(describe_point(rows[i], resolved(scenes[i])));
  const auto fits = fit_study(v1::HELIX, points);
  ASSERT_EQ(fits.size(), 2u);
  using Measured = const v1::Estimate& (v1::StudyRow::*)() const;
  for (const auto& [fit, measured, paper] : {std::tuple{&fits[0], Measured{&v1::StudyRow::mass_flux}, 0.75},
                                             std::tuple{&fits[1], Measured{&v1::StudyRow::mass_flux_z0_sigma}, 0.9}}) {
    const v1::Figure& figure = fit->figure();
    EXPECT_EQ(figure.x_axis(), "1/λ [1/m]");
    EXPECT_TRUE(figure.log_x()) << "1/λ spans 10 to 160 1/m";
    const v1::FigureSeries& observed = series(figure, "observed");
    ASSERT_EQ(observed.x_size(), 5);
    ASSERT_EQ(observed.y_error_size(), 5);
    for (int i = 0; i < 5; ++i) {
      EXPECT_NEAR(observed.x(i), 1 / wavelengths[static_cast<std::size_t>(i)], 1e-9);
      const v1::StudyRow& smooth = rows[0], &helix = rows[static_cast<std::size_t>(i) + 1];
      EXPECT_NEAR(observed.y(i), (helix.*measured)().mean() / (smooth.*measured)().mean(), 1e-12);
      EXPECT_GT(observed.y_error(i), 0);
    }
    const double fitted = fit->parameters(0).value();
    const auto law = [](double b) { return [=](double inverse) { return 1 - b * fits::helix_x(3.5 * kD, 1 / inverse); }; };
    expect_curve_on(series(figure, "fit"), observed, law(fitted));
    expect_curve_on(series(figure, "paper"), observed, law(paper));
  }
}

TEST(StudyFits, HelixFiguresAgainstXForSeveralDiameters) {
  std::vector<std::string> scenes;
  const auto rows = helix_rows({3.5, 5}, {0.05, 0.0125}, scenes);
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < rows.size(); ++i) points.push_back(describe_point(rows[i], resolved(scenes[i])));
  const auto fits = fit_study(v1::HELIX, points);
  const v1::Figure& figure = fits.at(0).figure();
  EXPECT_FALSE(figure.log_x());
  EXPECT_TRUE(figure.x_axis().starts_with("x = "));
  const v1::FigureSeries& observed = series(figure, "observed");
  ASSERT_EQ(observed.x_size(), 4);
  EXPECT_DOUBLE_EQ(observed.x(3), fits::helix_x(5 * kD, 0.0125));
  expect_curve_on(series(figure, "paper"), observed, [](double x) { return 1 - 0.75 * x; });
}

TEST(StudyFits, HelixBeverlooFigureHasAGroupPerWavelength) {
  std::vector<v1::StudyRow> rows;
  std::vector<StudyPoint> points;
  const std::vector<double> ratios{3, 3.5, 4, 5, 6};
  for (double df : ratios)
    for (double lambda : {0.025, 0.05}) {
      const double q = beverloo(df, 4.2, 1.13) * (1 - 1.05 * fits::helix_x(df * kD, lambda));
      rows.push_back(row(q, 0.01 * q, 1e-4, 1e-5));
    }
  for (std::size_t i = 0; i < rows.size(); ++i)
    points.push_back(describe_point(rows[i], resolved(scene(ratios[i / 2], "texture { helix { wavelength: " +
                                                                              std::string(i % 2 ? "0.05" : "0.025") +
                                                                              " } }"))));
  const v1::FitResult fit = fit_study(v1::HELIX_BEVERLOO, points).at(0);
  const v1::Figure& figure = fit.figure();
  ASSERT_EQ(figure.series_size(), 6);  // observed, fit, paper for each wavelength
  const v1::FigureSeries& observed = series(figure, "observed, λ = 25 mm");
  ASSERT_EQ(observed.x_size(), 5);
  EXPECT_EQ(observed.group(), "λ = 25 mm");
  EXPECT_EQ(series(figure, "fit: A = ").group(), "λ = 25 mm");
  EXPECT_DOUBLE_EQ(observed.x(1), 3.5 * kD * 1e3);
  const v1::FigureSeries& paper_at_50_mm = figure.series(5);
  EXPECT_EQ(paper_at_50_mm.label(), "paper: A = 4.2, k = 1.13, B = 1.05");
  EXPECT_EQ(paper_at_50_mm.group(), "λ = 50 mm");
  expect_curve_on(paper_at_50_mm, series(figure, "observed, λ = 50 mm"),
                  [](double d_mm) {
                    const double df = d_mm / (kD * 1e3);
                    return beverloo(df, 4.2, 1.13) * (1 - 1.05 * fits::helix_x(df * kD, 0.05));
                  });
}

TEST(StudyFits, JammingGivesT0AndTauPerRowAndTheOnsetLaw) {
  std::vector<v1::StudyRow> rows;
  std::vector<StudyPoint> points;
  const std::vector<double> fills{0.125, 0.15, 0.175, 0.2};
  for (double vf : fills) {
    rows.push_back(row(1e-3, 1e-4, 1e-4, 1e-5));
    v1::AxisValue& value = *rows.back().add_point_values();
    value.set_path("particles.fill_fraction");
    value.set_value(std::to_string(vf));
  }
  for (std::size_t i = 0; i < fills.size(); ++i) {
    v1::Scene four_seconds = resolved(scene(2.5, "", fills[i]));
    four_seconds.mutable_run()->set_duration(4);
    points.push_back(describe_point(rows[i], four_seconds));
    // 4 runs: jams at t0, t0 + 1, t0 + 2 and one that never jams; t0 = 0.012 / Vf^2.
    const double t0 = 0.012 / (fills[i] * fills[i]);
    points.back().jam_times = {t0 + 2, std::nullopt, t0, t0 + 1};
  }
  const auto fits = fit_study(v1::JAMMING, points);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(points[2].label, "particles.fill_fraction=0.175000");
  EXPECT_NEAR(parameter(fits[0], "t0 [" + points[2].label + "]").value(), 0.012 / (0.175 * 0.175), 1e-12);
  EXPECT_NEAR(parameter(fits[0], "tau [" + points[2].label + "]").value(), 1.0, 1e-12);  // t50 = the 2nd of 4
  EXPECT_FALSE(fits[0].has_r_squared());
  EXPECT_NEAR(parameter(fits[1], "a0").value(), 0.012, 1e-9);
  EXPECT_EQ(parameter(fits[1], "a0").paper(), 0.012);

  // n_jam(t) per row: a step line from (0, 0) up by 1/4 at each jam, to 3 of 4 jammed at the runs' end.
  const v1::Figure& steps = fits[0].figure();
  ASSERT_EQ(steps.series_size(), 4);
  const v1::FigureSeries& n_jam = series(steps, "Vf = 0.175");
  EXPECT_TRUE(n_jam.curve());
  const double t0 = 0.012 / (0.175 * 0.175);
  const std::vector<double> x{0, t0, t0, t0 + 1, t0 + 1, t0 + 2, t0 + 2, 4},
      y{0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75};
  ASSERT_EQ(n_jam.x_size(), 8);
  for (int i = 0; i < 8; ++i) {
    EXPECT_NEAR(n_jam.x(i), x[static_cast<std::size_t>(i)], 1e-12);
    EXPECT_DOUBLE_EQ(n_jam.y(i), y[static_cast<std::size_t>(i)]);
  }
  // t0 against Vf with the law.
  const v1::Figure& onset = fits[1].figure();
  const v1::FigureSeries& observed = series(onset, "observed");
  ASSERT_EQ(observed.x_size(), 4);
  EXPECT_EQ(observed.y_error_size(), 0) << "t0 is read off the runs, without an error";
  EXPECT_DOUBLE_EQ(observed.x(2), 0.175);
  EXPECT_NEAR(observed.y(2), t0, 1e-12);
  const double a0 = parameter(fits[1], "a0").value();
  expect_curve_on(series(onset, "fit"), observed, [=](double vf) { return a0 / (vf * vf); });
}

TEST(StudyFits, JammingWithoutJamsIsRefusedSayingSo) {
  v1::StudyRow r = row(1e-3, 1e-4, 1e-4, 1e-5);
  StudyPoint point = describe_point(r, resolved(scene(2.5)));
  point.jam_times = {std::nullopt, std::nullopt};
  try {
    fit_study(v1::JAMMING, std::vector<StudyPoint>{point});
    FAIL() << "fitted";
  } catch (const fits::FitError& e) {
    EXPECT_NE(std::string(e.what()).find("no run jammed, of 2"), std::string::npos) << e.what();
  }
}

TEST(StudyFits, LognormalPerRowFromItsPooledSamples) {
  v1::StudyRow r = row(7e-3, 1e-4, 3e-3, 1e-4);
  StudyPoint point = describe_point(r, resolved(scene(3.5)));
  std::mt19937 random(11);
  std::lognormal_distribution<double> flux(std::log(6e-3), 0.5);
  for (int i = 0; i < 4000; ++i) point.flux_z0_samples.push_back(flux(random));
  point.flux_z0_samples.push_back(0);
  const auto fits = fit_study(v1::LOGNORMAL, std::vector<StudyPoint>{point});
  ASSERT_EQ(fits.size(), 1u);
  const double mean = 6e-3 * std::exp(0.125);
  const auto& q0 = parameter(fits[0], "Q0 []");
  EXPECT_NEAR(q0.value(), mean, 3 * q0.standard_error());
  EXPECT_LT(q0.standard_error(), 0.02 * mean);
  EXPECT_NEAR(parameter(fits[0], "s []").value(), 0.5, 3 * parameter(fits[0], "s []").standard_error());
  EXPECT_EQ(parameter(fits[0], "samples left out (<= 0) []").value(), 1);

  // The histogram of the 4000 positive samples, a density: it integrates to 1 (every sample is in a
  // bin), and each bin's error is the Poisson error of its count.
  const v1::Figure& figure = fits[0].figure();
  ASSERT_EQ(figure.series_size(), 2);
  const v1::FigureSeries& histogram = series(figure, "ṁ₀ samples");
  const v1::FigureSeries& density = series(figure, "lognormal fit");
  ASSERT_GE(histogram.x_size(), 5);
  ASSERT_LE(histogram.x_size(), 50);  // Freedman-Diaconis, clamped to 5-50 bins
  ASSERT_EQ(histogram.y_error_size(), histogram.x_size());
  const double width = histogram.x(1) - histogram.x(0);
  double integral = 0;
  for (int i = 0; i < histogram.x_size(); ++i) {
    integral += histogram.y(i) * width;
    EXPECT_NEAR(histogram.y_error(i) * histogram.y_error(i) * 4000 * width, histogram.y(i), 1e-9 * histogram.y(i));
  }
  EXPECT_NEAR(integral, 1, 1e-9);
  // The fitted density: within 5 Poisson errors of its expected count in every bin (and 3 % for the
  // curvature over a bin), and
  // integrating to 1 over the samples' range less the tails beyond (~1/4000 each) and the midpoint rule's
  // error, both well under 1 %.
  const auto lognormal = fits::fit_lognormal(point.flux_z0_samples);
  double curve_integral = 0;
  for (int i = 0; i < histogram.x_size(); ++i) {
    const double expected = lognormal.density(histogram.x(i));
    curve_integral += expected * width;
    EXPECT_NEAR(histogram.y(i), expected, 5 * std::sqrt(expected / (4000 * width)) + 0.03 * expected) << "bin " << i;
  }
  EXPECT_NEAR(curve_integral, 1, 0.01);
  expect_curve_on(density, histogram, [&](double x) { return lognormal.density(x); });
  EXPECT_FALSE(figure.log_x());
}

TEST(StudyFits, LognormalsOfFluxesFarApartOnLogAxesWithBinsEvenInTheLogarithm) {
  std::vector<v1::StudyRow> rows(2, row(7e-3, 1e-4, 3e-3, 1e-4));
  for (double df : {3.5, 7.0}) {
    v1::AxisValue& value = *rows[df == 3.5 ? 0 : 1].add_point_values();
    value.set_path("pipe.diameter_ratio");
    value.set_value(df == 3.5 ? "3.5" : "7");
  }
  std::vector<StudyPoint> points{describe_point(rows[0], resolved(scene(3.5))), describe_point(rows[1], resolved(scene(7)))};
  std::mt19937 random(5);
  for (std::size_t i = 0; i < 2; ++i) {
    std::lognormal_distribution<double> flux(std::log(i == 0 ? 6e-3 : 6e-2), 0.4);
    for (int k = 0; k < 2000; ++k) points[i].flux_z0_samples.push_back(flux(random));
  }
  const v1::Figure figure = fit_study(v1::LOGNORMAL, points).at(0).figure();
  EXPECT_TRUE(figure.log_x());
  EXPECT_TRUE(figure.log_y());
  ASSERT_EQ(figure.series_size(), 4);
  for (const std::string row : {"Df = 3.5", "Df = 7"}) {
    const v1::FigureSeries& histogram = series(figure, row);
    EXPECT_EQ(histogram.group(), row);
    // Centres c_i of bins [e_i, e_i r]: c_i = e_i sqrt(r), the width e_i (r - 1) = c_i (sqrt(r) - 1/sqrt(r)).
    const double root_r = histogram.x(1) / histogram.x(0);
    double integral = 0;
    for (int i = 0; i < histogram.x_size(); ++i) {
      if (i > 0) {
        EXPECT_NEAR(histogram.x(i) / histogram.x(i - 1), root_r, 1e-9);
      }
      integral += histogram.y(i) * histogram.x(i) * (std::sqrt(root_r) - 1 / std::sqrt(root_r));
    }
    EXPECT_NEAR(integral, 1, 1e-9) << row;
  }
  EXPECT_EQ(figure.series(1).label(), "lognormal fit");
  EXPECT_EQ(figure.series(1).group(), "Df = 3.5") << "a row's curve shares its points' colour";
}

TEST(StudyFits, TexturesBesideFigure13) {
  const std::vector<std::string> textures{"", "texture { helix { wavelength: 0.023 } }",
                                          "texture { random { wavelength: 0.023 } }"};
  std::vector<v1::StudyRow> rows(3, row(2e-3, 1e-4, 1e-4, 1e-5));
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].mutable_mean_axial_velocity()->set_mean(0.5 + 0.1 * static_cast<double>(i));
    points.push_back(describe_point(rows[i], resolved(scene(2.5, textures[i]))));
  }
  EXPECT_EQ(points[0].texture, "smooth");
  EXPECT_EQ(points[2].texture, "random");
  EXPECT_EQ(points[2].texture_wavelength, 0.023);
  const auto fits = fit_study(v1::TEXTURES, points);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_NE(fits[0].law().find("the paper's Fig. 13 values, of Df 2.5, Vf 0.15, lambda 23 mm"), std::string::npos)
      << fits[0].law();
  EXPECT_EQ(parameter(fits[0], "<v_z> [helix, lambda 23 mm]").value(), 0.6);
  EXPECT_EQ(parameter(fits[0], "<v_z> [helix, lambda 23 mm]").paper(), 0.71);
  EXPECT_EQ(parameter(fits[0], "Q [random, lambda 23 mm]").paper(), 1.1e-3);
  EXPECT_FALSE(parameter(fits[0], "Q [smooth]").has_paper());
  EXPECT_TRUE(fits[0].notes().empty()) << fits[0].notes(0);
  EXPECT_FALSE(fits[0].has_figure());
}

// A sweep of other conditions than Fig. 13's is still tabulated, but without the paper's values beside its
// rows, and each such row is named in a note with what differs.
TEST(StudyFits, TexturesOfAnotherPipeFillOrWavelengthHaveNoPaperValuesAndANote) {
  struct Case {
    std::string scene;
    std::string row;  // as the fit names it
    std::string differences;
  };
  const std::vector<Case> cases{
      {scene(3.5, "texture { helix { wavelength: 0.023 } }"), "helix, lambda 23 mm", "Df 3.5"},
      {scene(2.5, "texture { random { wavelength: 0.023 } }", 0.1), "random, lambda 23 mm", "Vf 0.1"},
      {scene(2.5, "texture { helix { wavelength: 0.025 } }"), "helix, lambda 25 mm", "lambda 25 mm"},
      {"particles { count: 40 } pipe { diameter_ratio: 3 length: 0.1 } run { duration: 0.01 } "
       "texture { random { wavelength: 0.02 } }",
       "random, lambda 20 mm", "Df 3, a particle count rather than Vf, lambda 20 mm"},
  };
  for (const Case& c : cases) {
    std::vector<v1::StudyRow> rows{row(2e-3, 1e-4, 1e-4, 1e-5), row(2e-3, 1e-4, 1e-4, 1e-5)};
    v1::AxisValue& settle = *rows[1].add_point_values();  // not a texture axis: named in the row
    settle.set_path("measure.settle_time");
    settle.set_value("0.5");
    const std::vector<StudyPoint> points{
        describe_point(rows[0], resolved(c.scene)),
        describe_point(rows[1], resolved(scene(2.5, "texture { helix { wavelength: 0.023 } }")))};
    const auto fits = fit_study(v1::TEXTURES, points);
    ASSERT_EQ(fits.size(), 1u);
    EXPECT_FALSE(parameter(fits[0], "<v_z> [" + c.row + "]").has_paper()) << c.scene;
    EXPECT_FALSE(parameter(fits[0], "Q [" + c.row + "]").has_paper()) << c.scene;
    ASSERT_EQ(fits[0].notes_size(), 1) << c.scene;
    EXPECT_EQ(fits[0].notes(0), c.row + ": " + c.differences + ", not Fig. 13's conditions: no paper values beside it");
    // The row at the paper's conditions keeps its paper values.
    EXPECT_EQ(parameter(fits[0], "<v_z> [helix, lambda 23 mm, measure.settle_time=0.5]").paper(), 0.71);
  }
}

}  // namespace
}  // namespace pipeflow::server
