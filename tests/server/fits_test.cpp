// The fits recover known parameters from synthetic data with noise, with uncertainties that cover the
// truth about as often as standard errors should (68 % within one), over many datasets.
#include "fits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace pipeflow::fits {
namespace {

constexpr Grains kGrains{};  // the paper's: d = 1.2 mm, 2650 kg/m^3, g = 9.81 m/s^2
constexpr double kD35 = 3.5 * 1.2e-3;

// Noisy copies of exact values: each point gets Gaussian noise of `relative` times its value, with that
// as its standard error.
std::vector<Observation> noisy(const std::vector<Observation>& exact, double relative, std::mt19937& random) {
  std::vector<Observation> points = exact;
  for (Observation& p : points) {
    p.sigma = relative * std::abs(p.y);
    p.y += std::normal_distribution<double>(0, p.sigma)(random);
  }
  return points;
}

// Over `datasets` noisy copies: how often each parameter lies within one standard error of the truth,
// and the mean estimate.
struct Coverage {
  std::vector<double> within_one, mean;
};
Coverage coverage(const std::function<Fit(std::span<const Observation>)>& fit, const std::vector<Observation>& exact,
                  const Eigen::VectorXd& truth, double relative, int datasets = 400) {
  std::mt19937 random(12345);
  Coverage c{std::vector<double>(truth.size(), 0), std::vector<double>(truth.size(), 0)};
  for (int n = 0; n < datasets; ++n) {
    const Fit f = fit(noisy(exact, relative, random));
    for (Eigen::Index i = 0; i < truth.size(); ++i) {
      c.within_one[i] += std::abs(f.parameters[i] - truth[i]) <= f.standard_errors[i];
      c.mean[i] += f.parameters[i];
    }
  }
  for (std::size_t i = 0; i < c.mean.size(); ++i) {
    c.within_one[i] /= datasets;
    c.mean[i] /= datasets;
  }
  return c;
}

// 400 datasets: the fraction within one standard error is 0.683 +- 0.023; 0.6-0.77 is about 3.5 of those.
void expect_calibrated(const Coverage& c, const Eigen::VectorXd& truth, double bias_tolerance) {
  for (Eigen::Index i = 0; i < truth.size(); ++i) {
    EXPECT_GT(c.within_one[i], 0.60) << "parameter " << i;
    EXPECT_LT(c.within_one[i], 0.77) << "parameter " << i;
    EXPECT_NEAR(c.mean[i], truth[i], bias_tolerance * std::abs(truth[i])) << "parameter " << i;
  }
}

double beverloo_value(double D, double A, double k) { return beverloo_flux(D, A, k, kGrains); }

TEST(Fits, HelixXIsThatOfThePaper) {
  // docs/physics.md §10.3, Df 3.5: x = 0.0264, 0.2552, 0.7260, 0.9731 at lambda = 1000, 100, 25, 6.25 mm.
  EXPECT_NEAR(helix_x(kD35, 1.0), 0.0264, 5e-5);
  EXPECT_NEAR(helix_x(kD35, 0.1), 0.2552, 5e-5);
  EXPECT_NEAR(helix_x(kD35, 0.025), 0.7260, 5e-5);
  EXPECT_NEAR(helix_x(kD35, 0.00625), 0.9731, 5e-5);
}

TEST(Fits, BeverlooRecoversAAndKWithCalibratedErrors) {
  std::vector<Observation> exact;
  for (double df = 3.5; df <= 7.01; df += 0.5) exact.push_back({{df * kGrains.diameter}, beverloo_value(df * kGrains.diameter, 1.09, 0.59)});
  // The paper's own table (docs/physics.md §10.2) comes out exactly without noise.
  const Fit exact_fit = fit_beverloo([&] {
    auto p = exact;
    for (auto& o : p) o.sigma = 1e-3 * o.y;
    return p;
  }(), kGrains);
  EXPECT_NEAR(exact_fit.parameters[0], 1.09, 1e-6);
  EXPECT_NEAR(exact_fit.parameters[1], 0.59, 1e-6);
  EXPECT_NEAR(exact_fit.r_squared, 1, 1e-12);
  EXPECT_NEAR(exact.front().y, 6.519e-3, 0.001e-3);

  const Eigen::Vector2d truth(1.09, 0.59);
  expect_calibrated(coverage([](auto p) { return fit_beverloo(p, kGrains); }, exact, truth, 0.02), truth, 0.01);
}

TEST(Fits, HelixLawRecoversB) {
  std::vector<Observation> exact;
  for (double lambda : {1.0, 0.1, 0.05, 0.025, 0.0125, 0.00625})
    exact.push_back({{kD35, lambda}, helix_ratio(helix_x(kD35, lambda), 0.75)});
  const Eigen::VectorXd truth = Eigen::VectorXd::Constant(1, 0.75);
  // B's error is about 0.8 %, so the mean of 400 fits lies within 0.04 % of the truth (one s.e.): 0.2 %
  // allows 5 of those.
  expect_calibrated(coverage([](auto p) { return fit_helix_law(p); }, exact, truth, 0.03), truth, 0.002);
}

TEST(Fits, GivenErrorsSetTheUncertaintyAsTheCovarianceOfALinearLaw) {
  // y = 1 - B x is linear in B: with standard errors sigma_i its error is (sum x_i^2 / sigma_i^2)^(-1/2),
  // whatever the scatter. Exact data (residuals 0) would give 0 if the covariance were scaled by it.
  std::vector<Observation> exact;
  double information = 0;
  for (double lambda : {0.1, 0.05, 0.025, 0.0125}) {
    const double x = helix_x(kD35, lambda), sigma = 0.01 + 0.02 * x;
    exact.push_back({{kD35, lambda}, helix_ratio(x, 0.75), sigma});
    information += x * x / (sigma * sigma);
  }
  const Fit fit = fit_helix_law(exact, "C");
  EXPECT_EQ(fit.names, std::vector<std::string>{"C"});
  EXPECT_NEAR(fit.parameters[0], 0.75, 1e-9);
  EXPECT_NEAR(fit.standard_errors[0], 1 / std::sqrt(information), 1e-6 / std::sqrt(information));
}

TEST(Fits, HelixBeverlooRecoversAKAndBTogether) {
  std::vector<Observation> exact;
  for (double df : {2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 6.0, 7.0}) {
    const double D = df * kGrains.diameter;
    exact.push_back({{D, 0.025}, helix_beverloo_flux(D, 0.025, 4.2, 1.13, 1.05, kGrains)});
  }
  // docs/physics.md §10.3: eqn 11 at lambda = 25 mm gives 3.57e-3 kg/s at Df 3.5 and 7.41e-3 at Df 7.
  EXPECT_NEAR(exact[2].y, 3.57e-3, 0.01e-3);
  EXPECT_NEAR(exact[7].y, 7.41e-3, 0.01e-3);
  const Eigen::Vector3d truth(4.2, 1.13, 1.05);
  expect_calibrated(coverage([](auto p) { return fit_helix_beverloo(p, kGrains); }, exact, truth, 0.01), truth, 0.02);
}

TEST(Fits, JamOnsetLawRecoversA0) {
  std::vector<Observation> exact;
  for (double vf : {0.10, 0.125, 0.15, 0.175, 0.20, 0.25}) exact.push_back({{vf}, jam_onset(vf, 0.012)});
  EXPECT_NEAR(exact[3].y, 0.392, 0.001);  // docs/physics.md §10.4: t0 = 0.392 s at Vf = 0.175
  const Eigen::VectorXd truth = Eigen::VectorXd::Constant(1, 0.012);
  // a0's error is about 2 % (5 % per point, 6 points), the mean of 400 fits's 0.1 %: 0.4 % allows 4.
  expect_calibrated(coverage(fit_jam_onset, exact, truth, 0.05), truth, 0.004);
}

TEST(Fits, WithoutStandardErrorsTheScatterSetsTheUncertainty) {
  std::mt19937 random(7);
  std::vector<Observation> points;
  for (double df = 3.5; df <= 7.01; df += 0.25) {
    const double D = df * kGrains.diameter;
    points.push_back({{D}, beverloo_value(D, 1.09, 0.59) * (1 + std::normal_distribution<double>(0, 0.02)(random))});
  }
  const Fit small = fit_beverloo(points, kGrains);
  for (Observation& p : points) p.y = beverloo_value(p.x[0], 1.09, 0.59) + 3 * (p.y - beverloo_value(p.x[0], 1.09, 0.59));
  const Fit large = fit_beverloo(points, kGrains);
  EXPECT_NEAR(large.standard_errors[0] / small.standard_errors[0], 3, 0.3);
  EXPECT_LT(std::abs(small.parameters[0] - 1.09), 3 * small.standard_errors[0]);
}

TEST(Fits, RefuseTooFewPointsAndHalfGivenErrors) {
  const std::vector<Observation> two{{{0.0042}, 0.0065, 1e-4}, {{0.0048}, 0.0097, 1e-4}};
  EXPECT_THROW(fit_beverloo(two, kGrains), FitError);
  const std::vector<Observation> mixed{{{0.0042}, 0.0065, 1e-4}, {{0.0048}, 0.0097, 0}, {{0.006}, 0.018, 1e-4}};
  EXPECT_THROW(fit_beverloo(mixed, kGrains), FitError);
}

TEST(Fits, LognormalOfFluxSamples) {
  std::mt19937 random(3);
  std::lognormal_distribution<double> flux(std::log(7e-3), 0.4);
  std::vector<double> samples;
  for (int i = 0; i < 5000; ++i) samples.push_back(flux(random));
  samples.insert(samples.end(), {0.0, -1e-4});  // a slab flux can be zero or upward
  const Lognormal fit = fit_lognormal(samples);
  EXPECT_EQ(fit.used, 5000u);
  EXPECT_EQ(fit.left_out, 2u);
  EXPECT_NEAR(fit.mu, std::log(7e-3), 3 * fit.mu_error);
  EXPECT_NEAR(fit.s, 0.4, 3 * fit.s_error);
  EXPECT_NEAR(fit.mu_error, 0.4 / std::sqrt(5000.0), 1e-4);
  const double mean = 7e-3 * std::exp(0.08);  // exp(mu + s^2/2)
  EXPECT_NEAR(fit.mean, mean, 0.02 * mean);
  EXPECT_NEAR(fit.standard_deviation, mean * std::sqrt(std::expm1(0.16)), 0.03 * mean);
  // The density integrates to one.
  double integral = 0;
  for (double q = 1e-6; q < 0.1; q += 1e-6) integral += fit.density(q) * 1e-6;
  EXPECT_NEAR(integral, 1, 1e-3);
  EXPECT_THROW(fit_lognormal(std::vector<double>{1e-3, -1.0}), FitError);
}

TEST(Fits, JammingStatisticsFromJamTimes) {
  // 2000 runs: 1000 jam at 1.0, 1.001, ... s, the others never.
  std::vector<std::optional<double>> times;
  for (int i = 0; i < 2000; ++i) times.push_back(i % 2 == 0 ? std::optional(1.0 + 0.001 * (i / 2)) : std::nullopt);
  const Jamming j = jamming_statistics(times);
  EXPECT_EQ(j.runs, 2000u);
  EXPECT_EQ(j.jammed, 1000u);
  // n_jam exceeds 0.1 % with the third jam (3/2000 = 0.15 %; 2/2000 is exactly 0.1 %).
  ASSERT_TRUE(j.t0);
  EXPECT_DOUBLE_EQ(*j.t0, 1.002);
  ASSERT_TRUE(j.t50);
  EXPECT_DOUBLE_EQ(*j.t50, 1.999);  // the 1000th jam: half of the runs
  EXPECT_NEAR(*j.tau, 0.997, 1e-12);
  EXPECT_DOUBLE_EQ(j.fraction_at(0.5), 0);
  EXPECT_DOUBLE_EQ(j.fraction_at(1.0105), 11.0 / 2000);
  EXPECT_DOUBLE_EQ(j.fraction_at(5), 0.5);
  // Fewer than half jammed: no t50, no tau.
  times.resize(10);
  const Jamming few = jamming_statistics(times);
  EXPECT_EQ(few.jammed, 5u);
  EXPECT_TRUE(few.t0);
  EXPECT_TRUE(few.t50);  // 5 of 10
  times.push_back(std::nullopt);
  EXPECT_FALSE(jamming_statistics(times).t50);
}

}  // namespace
}  // namespace pipeflow::fits
