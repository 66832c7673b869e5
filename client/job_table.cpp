#include "job_table.h"

#include <algorithm>
#include <cctype>

#include "naming.h"

namespace pipeflow::client {

std::vector<v1::Job> list_jobs(Connection& connection, const v1::ListJobsRequest& request) {
  return connection.call_all_pages(&v1::Pipeflow::StubInterface::ListJobs, request, &v1::ListJobsResponse::mutable_jobs);
}

std::string state_name(v1::JobState state) {
  std::string name = v1::JobState_Name(state);
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return name;
}

std::string counts_text(const v1::SweepCounts& counts, bool omit_empty) {
  std::string text;
  for (const auto& [count, state] : {std::pair{counts.queued(), "queued"}, std::pair{counts.running(), "running"},
                                     std::pair{counts.succeeded(), "succeeded"}, std::pair{counts.failed(), "failed"},
                                     std::pair{counts.cancelled(), "cancelled"}})
    if (count > 0 || !omit_empty) text += (text.empty() ? "" : ", ") + std::to_string(count) + " " + state;
  return text;
}

std::vector<std::pair<std::string, v1::JobState>> named_states() {
  std::vector<std::pair<std::string, v1::JobState>> states;
  const google::protobuf::EnumDescriptor& type = *v1::JobState_descriptor();
  for (int i = 0; i < type.value_count(); ++i) {
    const auto state = static_cast<v1::JobState>(type.value(i)->number());
    if (state != v1::JOB_STATE_UNSPECIFIED) states.emplace_back(state_name(state), state);
  }
  return states;
}

std::string point_text(const google::protobuf::RepeatedPtrField<v1::AxisValue>& values) {
  std::string text;
  for (const v1::AxisValue& value : values)
    text += (text.empty() ? "" : ", ") + value.path() + "=" + value.value();
  return text;
}

std::optional<double> percent_done(const v1::Progress& progress) {
  if (progress.total_steps() == 0) return std::nullopt;
  return 100.0 * static_cast<double>(progress.step()) / static_cast<double>(progress.total_steps());
}

std::string progress_text(const v1::Progress& progress) {
  std::string text;
  if (const auto percent = percent_done(progress)) text = formatted("%.0f%%, ", *percent);
  text += formatted("t = %.4g s, Q = %.4g kg/s, ", progress.simulated_time(), progress.mass_flux());
  if (progress.jammed())
    text += "jammed";
  else if (progress.has_below_jam_speed_since())
    text += formatted("below jam speed since t = %.4g s", progress.below_jam_speed_since());
  else
    text += "flowing";
  return text + formatted(", %.3g particle-steps/s", progress.particle_steps_per_second());
}

std::optional<double> mass_flux(const v1::Job& job) {
  if (job.state() != v1::SUCCEEDED || job.summary().samples() == 0) return std::nullopt;
  return job.summary().mass_flux();
}

void print_jobs(std::ostream& out, const std::vector<v1::Job>& jobs, OutputFormat format) {
  if (format == OutputFormat::json) {
    print_json_array(out, jobs);
    return;
  }
  Table table{{{"id"},
               {"name"},
               {"sweep"},
               {"point"},
               {"state"},
               {"progress"},
               {"Q", "Q [kg/s]"},
               {"jammed"},
               {"attempts"},
               {"worker"},
               {"labels"}},
              {}};
  for (const v1::Job& job : jobs) {
    Cell progress, flux, jammed;
    if (const auto percent = percent_done(job.progress()); job.state() == v1::RUNNING && percent)
      progress = Percent{*percent};
    if (const auto q = mass_flux(job)) flux = *q;
    if (job.state() == v1::SUCCEEDED) jammed = job.summary().jammed();
    if (job.state() == v1::RUNNING) jammed = job.progress().jammed();
    table.rows.push_back({job.id(), job.name(), job.sweep_id(), point_text(job.point_values()),
                          state_name(job.state()), progress, flux, jammed, std::uint64_t{job.attempts()},
                          job.worker_id(), labels_text(job.labels())});
  }
  print_table(out, table, format);
}

}  // namespace pipeflow::client
