#include "job_messages.h"

#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <sstream>

#include "scene/scene_file.h"
#include "scene/scene_preparation.h"
#include "sweep.h"

namespace pipeflow::server {
namespace {

using google::protobuf::util::JsonStringToMessage;
using google::protobuf::util::TimeUtil;

google::protobuf::Timestamp to_message(Timestamp time) {
  return TimeUtil::MillisecondsToTimestamp(time.time_since_epoch().count());
}

void add_labels(const Labels& labels, google::protobuf::RepeatedPtrField<v1::Label>& out) {
  for (const auto& [key, value] : labels) {
    v1::Label& label = *out.Add();
    label.set_key(key);
    label.set_value(value);
  }
}

}  // namespace

v1::JobState to_message(JobState state) {
  switch (state) {
    case JobState::queued: return v1::QUEUED;
    case JobState::running: return v1::RUNNING;
    case JobState::succeeded: return v1::SUCCEEDED;
    case JobState::failed: return v1::FAILED;
    case JobState::cancelled: return v1::CANCELLED;
  }
  return v1::JOB_STATE_UNSPECIFIED;
}

v1::Job to_message(const Job& job, const LiveView& live, const JobMessageOptions& options) {
  v1::Job message;
  message.set_id(to_string(job.id));
  if (job.sweep) message.set_sweep_id(to_string(*job.sweep));
  message.set_sweep_point(static_cast<std::uint64_t>(job.sweep_point));
  for (v1::AxisValue& value : point_values_of(job)) *message.add_point_values() = std::move(value);
  message.set_state(to_message(job.state));
  if (options.with_scenes) {
    // Stored scenes were validated at submission; one that no longer parses is reported, not fatal.
    try {
      *message.mutable_scene() = scene::parse_scene(job.scene_text, to_string(job.id), false);
      *message.mutable_resolved_scene() = scene::parse_scene(job.resolved_text, to_string(job.id), false);
    } catch (const std::exception& e) {
      message.mutable_failure()->set_message(std::string("the stored scene does not load: ") + e.what());
    }
  }
  message.set_scene_hash(job.scene_hash);
  message.set_code_version(job.code_version);
  if (job.result_of) message.set_result_of(to_string(*job.result_of));
  message.set_attempts(static_cast<std::uint32_t>(job.failed_attempts));
  message.set_max_attempts(static_cast<std::uint32_t>(options.max_attempts));
  if (job.worker_id) message.set_worker_id(*job.worker_id);
  *message.mutable_submitted_at() = to_message(job.created_at);
  if (job.started_at) *message.mutable_started_at() = to_message(*job.started_at);
  if (is_finished(job.state)) *message.mutable_finished_at() = to_message(job.updated_at);
  if (const auto progress = live.progress(job.id)) *message.mutable_progress() = *progress;
  if (const auto summary = summary_of(job)) *message.mutable_summary() = *summary;
  if (job.failure_reason) *message.mutable_failure() = failure_from_text(*job.failure_reason);
  if (job.checkpoint_step) {
    message.set_checkpoint_step(static_cast<std::uint64_t>(*job.checkpoint_step));
    message.set_checkpoint_time(job.checkpoint_time);
  }
  message.set_releases(static_cast<std::uint32_t>(job.releases));
  message.set_lost_workers(static_cast<std::uint32_t>(job.lost_workers));
  message.set_max_lost_workers(static_cast<std::uint32_t>(options.max_lost_workers));
  if (job.name) message.set_name(*job.name);
  add_labels(job.labels, *message.mutable_labels());
  if (job.result_path) {
    std::error_code error;
    const auto size = std::filesystem::file_size(options.data_dir / *job.result_path, error);
    if (!error) message.set_result_size(size);
  }
  return message;
}

v1::SweepCounts counts_message(const std::array<std::int64_t, kJobStateCount>& jobs_in) {
  const auto in = [&](JobState state) { return static_cast<std::uint64_t>(jobs_in[static_cast<int>(state)]); };
  v1::SweepCounts counts;
  counts.set_queued(in(JobState::queued));
  counts.set_running(in(JobState::running));
  counts.set_succeeded(in(JobState::succeeded));
  counts.set_failed(in(JobState::failed));
  counts.set_cancelled(in(JobState::cancelled));
  return counts;
}

v1::SweepSummary to_message(const Sweep& sweep) {
  v1::SweepSummary message;
  message.set_id(to_string(sweep.id));
  if (sweep.name) message.set_name(*sweep.name);
  add_labels(sweep.labels, *message.mutable_labels());
  message.set_points(static_cast<std::uint64_t>(sweep.job_count()));
  *message.mutable_counts() = counts_message(sweep.job_counts);
  *message.mutable_created_at() = to_message(sweep.created_at);
  return message;
}

std::optional<v1::RunSummary> summary_of(const Job& job) {
  v1::RunSummary summary;
  if (!job.summary_json || !JsonStringToMessage(*job.summary_json, &summary).ok()) return std::nullopt;
  return summary;
}

std::string lost_workers_failure(int max_lost_workers) {
  v1::Failure failure;
  failure.set_kind(v1::LOST_WORKERS);
  failure.set_message("its workers stopped heartbeating " + std::to_string(max_lost_workers) +
                      " times (pipeflow-server --max-lost-workers): a scene that kills whatever runs it "
                      "(memory, a crash), or workers that keep dying; pipeflow retry runs it again");
  return to_json(failure);
}

v1::Failure failure_from_text(const std::string& text) {
  v1::Failure failure;
  if (!JsonStringToMessage(text, &failure).ok()) {
    failure.Clear();
    failure.set_kind(v1::WORKER_ERROR);
    failure.set_message(text);
  }
  return failure;
}

SceneToRun scene_to_run(const v1::Scene& given, const v1::Scene& resolved, std::string_view code_version,
                        std::int64_t sweep_point, const std::vector<v1::AxisValue>& point_values) {
  return {.text = scene::print_scene(given),
          .resolved_text = scene::print_scene(resolved),
          .code_version = std::string(code_version),
          .hash = canonical_scene_hash(resolved, code_version),
          .sweep_point = sweep_point,
          .point_values = serialized_point_values(point_values)};
}

std::string queued_jobs_text(const CodeBacklog& code) {
  return std::to_string(code.queued) + (code.queued == 1 ? " queued job waits" : " queued jobs wait") +
         " for code " + code.code_version;
}

std::string serialized_point_values(const std::vector<v1::AxisValue>& values) {
  v1::PointValues message;
  for (const v1::AxisValue& value : values) *message.add_values() = value;
  return message.SerializeAsString();
}

std::vector<v1::AxisValue> point_values_of(const Job& job) {
  v1::PointValues values;
  if (!values.ParseFromString(job.point_values)) return {};
  return {values.values().begin(), values.values().end()};
}

JobStore::Upgrade version1_upgrade() {
  return [](const JobStore::Version1Job& old) -> Result<SceneToRun> {
    std::vector<v1::AxisValue> values;
    std::istringstream lines(old.point_values_text);
    for (std::string line; std::getline(lines, line);) {
      const auto equals = line.find('=');
      if (equals == std::string::npos) continue;
      v1::AxisValue& value = values.emplace_back();
      value.set_path(line.substr(0, equals));
      value.set_value(line.substr(equals + 1));
    }
    try {
      const v1::Scene given = scene::parse_scene(old.scene_text, "the stored scene", false);
      return scene_to_run(given, scene::prepare_scene(given).resolved, JobStore::kLegacyCodeVersion, 0, values);
    } catch (const scene::SceneError& e) {
      return Status(StatusCode::failed_precondition, std::string("the stored scene no longer loads: ") + e.what());
    }
  };
}

}  // namespace pipeflow::server
