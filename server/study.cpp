#include "study.h"

#include <cmath>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "job_messages.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "scene/scene_file.h"
#include "study_fits.h"

namespace pipeflow::server {
namespace {

// One row while its runs are collected; the seeds are the runs of a row.
struct Runs {
  v1::StudyRow row;
  std::vector<double> mass_flux, velocity, sigma, wall_time;
  int jammed = 0;
  std::string resolved_text;  // of its first run: the rows' runs differ in the seed only
  std::vector<std::optional<double>> jam_times;
  std::vector<std::string> result_paths;
};

// The job's point without its seed: the values that name its row.
std::vector<v1::AxisValue> row_values(const Job& job) {
  std::vector<v1::AxisValue> values = point_values_of(job);
  std::erase_if(values, [](const v1::AxisValue& value) { return value.path() == "seed"; });
  return values;
}

v1::Estimate estimate(const std::vector<double>& values) {
  v1::Estimate result;
  if (values.empty()) return result;
  double mean = 0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double squares = 0;
  for (double v : values) squares += (v - mean) * (v - mean);
  result.set_mean(mean);
  if (values.size() > 1)
    result.set_standard_error(std::sqrt(squares / static_cast<double>(values.size() - 1) /
                                        static_cast<double>(values.size())));
  return result;
}

std::vector<Runs> rows_of(std::span<const Job> jobs) {
  std::vector<Runs> rows;
  std::map<std::string, std::size_t> row_of_point;
  for (const Job& job : jobs) {
    std::vector<v1::AxisValue> values = row_values(job);
    const auto [entry, is_new] = row_of_point.try_emplace(serialized_point_values(values), rows.size());
    if (is_new) {
      Runs& runs = rows.emplace_back();
      for (v1::AxisValue& value : values) *runs.row.add_point_values() = std::move(value);
      runs.resolved_text = job.resolved_text;
    }
    Runs& runs = rows[entry->second];
    runs.row.set_runs(runs.row.runs() + 1);
    const std::optional<v1::RunSummary> summary = summary_of(job);
    if (job.state != JobState::succeeded || !summary) continue;
    runs.row.set_succeeded(runs.row.succeeded() + 1);
    runs.mass_flux.push_back(summary->mass_flux());
    runs.velocity.push_back(summary->mean_axial_velocity());
    runs.sigma.push_back(summary->mass_flux_z0_sigma());
    runs.wall_time.push_back(summary->wall_time());
    runs.jammed += summary->jammed();
    runs.jam_times.push_back(summary->has_jam_time() ? std::optional(summary->jam_time()) : std::nullopt);
    if (job.result_path) runs.result_paths.push_back(*job.result_path);
  }
  for (Runs& runs : rows) {
    *runs.row.mutable_mass_flux() = estimate(runs.mass_flux);
    *runs.row.mutable_mean_axial_velocity() = estimate(runs.velocity);
    *runs.row.mutable_mass_flux_z0_sigma() = estimate(runs.sigma);
    *runs.row.mutable_wall_time() = estimate(runs.wall_time);
    if (runs.row.succeeded() > 0) runs.row.set_jammed_fraction(static_cast<double>(runs.jammed) / runs.row.succeeded());
  }
  return rows;
}

// A row's scene with every default applied, as stored with its first run at submission.
v1::Scene stored_scene(const std::string& resolved_text, const std::string& origin) {
  try {
    return scene::parse_scene(resolved_text, origin, false);
  } catch (const scene::SceneError& e) {
    throw StoredDataError(std::string("a stored scene no longer loads: ") + e.what());
  }
}

// The samples of mdot(t, z = 0) from the settle time on in a run file (as its summary's statistics).
void append_flux_z0_samples(const std::filesystem::path& file, std::vector<double>& samples) {
  try {
    const runfile::RunFile run(file);
    const runfile::TimeSeries flux = runfile::observable(runfile::kMassFluxZ0);
    const auto times = run.read(flux.time()).values;
    const auto values = run.read(flux.value()).values;
    const double settle_time = run.read(runfile::derived_value("settle_time")).values.at(0);
    for (std::size_t i = 0; i < values.size() && i < times.size(); ++i)
      if (times[i] >= settle_time) samples.push_back(values[i]);
  } catch (const std::exception& e) {  // a file that does not read, or lacks a dataset
    throw StoredDataError(std::string("a stored result file does not read: ") + e.what());
  }
}

}  // namespace

v1::Study build_study(std::span<const Job> jobs, const v1::GetStudyRequest& request,
                      const std::filesystem::path& data_dir) {
  v1::Study study;
  study.set_sweep_id(request.sweep_id());
  if (!jobs.empty())
    for (const v1::AxisValue& value : row_values(jobs.front())) study.add_parameters(value.path());
  std::vector<Runs> rows = rows_of(jobs);
  for (Runs& runs : rows) *study.add_rows() = std::move(runs.row);
  if (request.fit() == v1::NO_FIT) return study;

  // The points refer to the study's rows, which stay where they are while the fits are added.
  std::vector<StudyPoint> points;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    points.push_back(describe_point(study.rows(static_cast<int>(i)), stored_scene(rows[i].resolved_text, request.sweep_id())));
    points.back().jam_times = std::move(rows[i].jam_times);
    if (request.fit() != v1::LOGNORMAL) continue;
    // A file that does not read leaves its run out of the row's samples, and the row says so.
    std::vector<std::string> unreadable;
    for (const std::string& path : rows[i].result_paths) {
      try {
        append_flux_z0_samples(data_dir / path, points.back().flux_z0_samples);
      } catch (const StoredDataError&) {
        unreadable.push_back(path);
      }
    }
    if (!unreadable.empty()) {
      std::string problem = std::to_string(unreadable.size()) + " of its result files do not read (";
      for (std::size_t k = 0; k < unreadable.size() && k < 3; ++k) problem += (k > 0 ? ", " : "") + unreadable[k];
      study.mutable_rows(static_cast<int>(i))->set_problem(problem + (unreadable.size() > 3 ? ", ..." : "") +
                                                           "): their runs are left out of the fit");
    }
  }
  for (v1::FitResult& fit : fit_study(request.fit(), points)) *study.add_fits() = std::move(fit);
  return study;
}

}  // namespace pipeflow::server
