// The study's fits: which rows each law takes and how their means and errors become its points.
#include "study_fits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scene_file.h"
#include "scene_preparation.h"

namespace pipeflow::server {
namespace {

constexpr double kD = 1.2e-3;  // the paper's particle diameter, m

v1::Scene resolved(const std::string& text) {
  return worker::prepare_scene(worker::parse_scene(text, "test", false)).resolved;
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
  EXPECT_NEAR(parameter(fits[0], "A").value(), 1.09, 1e-4);
  EXPECT_NEAR(parameter(fits[0], "k").value(), 0.59, 1e-4);
  EXPECT_EQ(parameter(fits[0], "A").paper(), 1.09);
  EXPECT_NEAR(fits[0].r_squared(), 1, 1e-9);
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
    points.push_back(describe_point(rows[i], resolved(scene(2.5, "", fills[i]))));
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
  const auto fits = fit_study(v1::TEXTURES, points);
  ASSERT_EQ(fits.size(), 1u);
  EXPECT_EQ(parameter(fits[0], "<v_z> [helix]").value(), 0.6);
  EXPECT_EQ(parameter(fits[0], "<v_z> [helix]").paper(), 0.71);
  EXPECT_EQ(parameter(fits[0], "Q [random]").paper(), 1.1e-3);
  EXPECT_FALSE(parameter(fits[0], "Q [smooth]").has_paper());
}

}  // namespace
}  // namespace pipeflow::server
