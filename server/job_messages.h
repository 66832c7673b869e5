#pragma once
// The store's rows as the contract's messages, and back: jobs, summaries, failures and sweep points.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "job_store.h"
#include "live_view.h"
#include "pipeflow/v1/json_mapping.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

struct JobMessageOptions {
  bool with_scenes = false;  // the scene as submitted and resolved (GetJob), not in lists
  std::filesystem::path data_dir;  // result paths are relative to it
  int max_attempts = 0;
  int max_lost_workers = 0;
};

v1::Job to_message(const Job& job, const LiveView& live, const JobMessageOptions& options);
v1::JobState to_message(JobState state);
v1::SweepSummary to_message(const Sweep& sweep);
// How many jobs are in each state (indexed by JobState).
v1::SweepCounts counts_message(const std::array<std::int64_t, kJobStateCount>& jobs_in);

// Summaries and failures are stored as the JSON of their messages (pipeflow::to_json), as clients get them.
// The job's stored summary; empty when it has none.
std::optional<v1::RunSummary> summary_of(const Job& job);
// The failure a job whose workers were lost max_lost_workers times is stored with
// (JobStore::Options::lost_workers_failure).
std::string lost_workers_failure(int max_lost_workers);
// Empty message when the stored text is not JSON of it (a reason written by the store itself).
v1::Failure failure_from_text(const std::string& text);

// A scene as the store keeps it: as given and as resolved at submission (both printed), the code identity
// it is submitted under with the canonical hash of the resolved scene and that identity, and its sweep
// point with the point's axis values.
SceneToRun scene_to_run(const v1::Scene& given, const v1::Scene& resolved, std::string_view code_version,
                        std::int64_t sweep_point = 0, const std::vector<v1::AxisValue>& point_values = {});
// "12 queued jobs wait for code 0.1.0+1a2b3c4d5e6f7a8b" (or "1 queued job waits ..."), as the server
// tells workers and its log which code the queue waits for.
std::string queued_jobs_text(const CodeBacklog& code);
// Axis values as the store keeps them: a serialized PointValues (a message without maps, so equal values
// give equal bytes, which the study uses to group rows).
std::string serialized_point_values(const std::vector<v1::AxisValue>& values);
// The axis values stored with a job by scene_to_run.
std::vector<v1::AxisValue> point_values_of(const Job& job);

// JobStore::Options::upgrade_version1: a version-1 job's scene resolved and hashed for the code it was
// submitted under, JobStore::kLegacyCodeVersion (never the server's own: its result is of the old code),
// its "path=value" lines as axis values. A stored scene that no longer loads is refused with its reason.
JobStore::Upgrade version1_upgrade();

}  // namespace pipeflow::server
