// The study of a sweep's jobs, without a server: rows over the seeds, their statistics, and what a fit
// needs from the stored scenes.
#include "study.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "fits.h"
#include "job_messages.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace pipeflow::server {
namespace {

// A small scene that validates; the fits read the pipe diameter from it.
std::string scene_text(double diameter_ratio) {
  return "particles { fill_fraction: 0.15 } pipe { diameter_ratio: " + std::to_string(diameter_ratio) +
         " length: 0.1 } run { duration: 0.01 }";
}

// A job of the sweep at (diameter_ratio, seed); succeeded with the summary's values, or in `state`.
Job job(double diameter_ratio, int seed, double mass_flux, double wall_time, bool jammed,
        JobState state = JobState::succeeded) {
  std::vector<v1::AxisValue> values(2);
  values[0].set_path("pipe.diameter_ratio");
  values[0].set_value(std::to_string(diameter_ratio));
  values[1].set_path("seed");
  values[1].set_value(std::to_string(seed));
  const v1::Scene given = scene::parse_scene(scene_text(diameter_ratio), "test", false);
  const SceneToRun stored = scene_to_run(given, scene::prepare_scene(given).resolved, "test", 0, values);
  Job j;
  j.point_values = stored.point_values;
  j.scene_text = stored.text;
  j.resolved_text = stored.resolved_text;
  j.state = state;
  if (state == JobState::succeeded) {
    v1::RunSummary summary;
    summary.set_mass_flux(mass_flux);
    summary.set_mean_axial_velocity(10 * mass_flux);
    summary.set_mass_flux_z0_sigma(mass_flux / 10);
    summary.set_wall_time(wall_time);
    summary.set_jammed(jammed);
    if (jammed) summary.set_jam_time(0.005);
    j.summary_json = to_json(summary);
  } else {
    j.failure_reason = R"({"kind": "UNSTABLE", "message": "NaN"})";
  }
  return j;
}

v1::GetStudyRequest request(v1::StudyFit fit = v1::NO_FIT) {
  v1::GetStudyRequest r;
  r.set_sweep_id("s1");
  r.set_fit(fit);
  return r;
}

TEST(Study, GroupsTheJobsIntoOneRowPerPointOverTheSeeds) {
  // Points in sweep order: the diameter varies slowest, the seed fastest.
  const std::vector<Job> jobs{job(4, 1, 1, 10, false), job(4, 2, 2, 20, false), job(4, 3, 4, 30, false),
                              job(5, 1, 3, 10, false), job(5, 2, 5, 10, false), job(5, 3, 7, 10, false)};
  const v1::Study study = build_study(jobs, request(), "");
  EXPECT_EQ(study.sweep_id(), "s1");
  ASSERT_EQ(study.parameters_size(), 1);  // the seed is what the rows are over, not a parameter
  EXPECT_EQ(study.parameters(0), "pipe.diameter_ratio");
  ASSERT_EQ(study.rows_size(), 2);
  for (int i = 0; i < 2; ++i) {
    const v1::StudyRow& row = study.rows(i);
    ASSERT_EQ(row.point_values_size(), 1);
    EXPECT_EQ(row.point_values(0).path(), "pipe.diameter_ratio");
    EXPECT_EQ(row.point_values(0).value(), std::to_string(4.0 + i));
    EXPECT_EQ(row.runs(), 3u);
    EXPECT_EQ(row.succeeded(), 3u);
  }
  EXPECT_EQ(study.fits_size(), 0);
}

TEST(Study, EstimatesAreTheMeanAndItsStandardErrorOverTheSeeds) {
  const std::vector<Job> jobs{job(4, 1, 1, 10, true), job(4, 2, 2, 20, false), job(4, 3, 4, 60, false)};
  const v1::StudyRow row = build_study(jobs, request(), "").rows(0);
  // Q: 1, 2, 4. Mean 7/3; squared deviations 16/9 + 1/9 + 25/9 = 14/3; s^2 = 7/3; s.e. = sqrt(7/3 / 3) = sqrt(7)/3.
  EXPECT_DOUBLE_EQ(row.mass_flux().mean(), 7.0 / 3);
  EXPECT_DOUBLE_EQ(row.mass_flux().standard_error(), std::sqrt(7.0) / 3);
  EXPECT_DOUBLE_EQ(row.mean_axial_velocity().mean(), 70.0 / 3);
  EXPECT_DOUBLE_EQ(row.mean_axial_velocity().standard_error(), 10 * std::sqrt(7.0) / 3);
  EXPECT_DOUBLE_EQ(row.mass_flux_z0_sigma().mean(), 0.7 / 3);
  // Wall time: 10, 20, 60. Mean 30; squared deviations 400 + 100 + 900 = 1400; s^2 = 700; s.e. = sqrt(700 / 3).
  EXPECT_DOUBLE_EQ(row.wall_time().mean(), 30);
  EXPECT_DOUBLE_EQ(row.wall_time().standard_error(), std::sqrt(700.0 / 3));
  EXPECT_DOUBLE_EQ(row.jammed_fraction(), 1.0 / 3);
}

TEST(Study, AFailedJobIsARunButNotASucceededOne) {
  const std::vector<Job> jobs{job(4, 1, 1, 10, false), job(4, 2, 0, 0, false, JobState::failed),
                              job(4, 3, 3, 10, true)};
  const v1::StudyRow row = build_study(jobs, request(), "").rows(0);
  EXPECT_EQ(row.runs(), 3u);
  EXPECT_EQ(row.succeeded(), 2u);
  // Over the two that succeeded: Q 1 and 3, mean 2, s^2 = 2, s.e. = sqrt(2 / 2) = 1.
  EXPECT_DOUBLE_EQ(row.mass_flux().mean(), 2);
  EXPECT_DOUBLE_EQ(row.mass_flux().standard_error(), 1);
  EXPECT_DOUBLE_EQ(row.jammed_fraction(), 0.5);
}

TEST(Study, OneRunHasAStandardErrorOf0AndNoRunHasZeros) {
  const std::vector<Job> jobs{job(4, 1, 2, 10, true), job(5, 1, 0, 0, false, JobState::queued)};
  const v1::Study study = build_study(jobs, request(), "");
  ASSERT_EQ(study.rows_size(), 2);
  EXPECT_DOUBLE_EQ(study.rows(0).mass_flux().mean(), 2);
  EXPECT_EQ(study.rows(0).mass_flux().standard_error(), 0);
  EXPECT_EQ(study.rows(0).jammed_fraction(), 1);
  EXPECT_EQ(study.rows(1).runs(), 1u);
  EXPECT_EQ(study.rows(1).succeeded(), 0u);
  EXPECT_EQ(study.rows(1).mass_flux().mean(), 0);
  EXPECT_EQ(study.rows(1).jammed_fraction(), 0);
}

TEST(Study, AFitTakesTheRowsScenesAndSaysWhenTheRowsDoNotAllowIt) {
  std::vector<Job> jobs;
  for (const double df : {3.5, 4.0, 5.0})
    for (int seed = 1; seed <= 2; ++seed) {
      const double q = 1.09 * 2650 * std::sqrt(9.81) * std::pow((df - 0.59) * 1.2e-3, 2.5);
      jobs.push_back(job(df, seed, q * (1 + 0.01 * seed), 10, false));
    }
  const v1::Study study = build_study(jobs, request(v1::BEVERLOO), "");
  ASSERT_EQ(study.fits_size(), 1);
  EXPECT_EQ(study.fits(0).points(), 3u);

  EXPECT_THROW(build_study({}, request(v1::BEVERLOO), ""), fits::FitError);  // no rows
}

TEST(Study, AStoredSceneThatNoLongerLoadsIsTheServersFaultAndOnlyAFitReadsIt) {
  std::vector<Job> jobs{job(4, 1, 1, 10, false), job(4, 2, 2, 10, false)};
  for (Job& j : jobs) j.resolved_text = "pipe { no_such_field: 1 }";
  EXPECT_EQ(build_study(jobs, request(), "").rows_size(), 1);
  try {
    (void)build_study(jobs, request(v1::BEVERLOO), "");
    ADD_FAILURE() << "no StoredDataError";
  } catch (const StoredDataError& e) {
    EXPECT_TRUE(std::string(e.what()).starts_with("a stored scene no longer loads: ")) << e.what();
  }
}

}  // namespace
}  // namespace pipeflow::server
