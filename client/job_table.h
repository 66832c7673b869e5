#pragma once
// Jobs as `jobs` and `watch` list them, and the names the client gives their states.
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "connection.h"
#include "output.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client {

// Every job that matches the request's filter, following next_page_token to the last page.
std::vector<v1::Job> list_jobs(Connection& connection, const v1::ListJobsRequest& request);

// "queued", "running", "succeeded", "failed", "cancelled".
std::string state_name(v1::JobState state);
// Every state a job can be in, by name (for --state).
std::vector<std::pair<std::string, v1::JobState>> named_states();

// A sweep's jobs by state: "3 queued, 0 running, 1 succeeded, 0 failed, 0 cancelled", or without the
// states no job is in ("3 queued, 1 succeeded") when `omit_empty`.
std::string counts_text(const v1::SweepCounts& counts, bool omit_empty);

// "pipe.diameter_ratio=4, seed=2".
std::string point_text(const google::protobuf::RepeatedPtrField<v1::AxisValue>& values);
// How far a job got, in percent; none without a step count.
std::optional<double> percent_done(const v1::Progress& progress);
// "42%, t = 0.84 s, Q = 0.006881 kg/s, flowing, 5.6e+07 particle-steps/s": the jam state before the
// speed, so that a line cut to the terminal's width keeps it.
std::string progress_text(const v1::Progress& progress);
// The mean mass flux of a succeeded job; none before that, or when it ended before its settle time.
std::optional<double> mass_flux(const v1::Job& job);

// Table and CSV: id, name, sweep, point, state, progress, Q, jammed, attempts, worker, labels. JSON: an
// array of the Job messages.
void print_jobs(std::ostream& out, const std::vector<v1::Job>& jobs, OutputFormat format);

}  // namespace pipeflow::client
