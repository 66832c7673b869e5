// pipeflow show JOB: one job with its scene, summary or failure.
#include <google/protobuf/util/time_util.h>

#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "job_table.h"
#include "naming.h"
#include "output.h"
#include "scene/scene_file.h"
#include "summary/run_summary.h"

namespace pipeflow::client {

namespace {
struct ShowOptions {
  std::string job;
  OutputFormat format = OutputFormat::table;
};

// Every line of text after the first indented by two spaces, so that it reads as one value.
std::string indented(const std::string& text) {
  std::string result;
  for (char c : text) result += c == '\n' ? std::string("\n  ") : std::string(1, c);
  while (!result.empty() && (result.back() == ' ' || result.back() == '\n')) result.pop_back();
  return result;
}

void print_for_people(std::ostream& out, const v1::Job& job) {
  auto row = [&out](const char* name, const std::string& value) {
    if (!value.empty()) out << name << ": " << value << '\n';
  };
  auto time = [](const google::protobuf::Timestamp& t) {
    return t.seconds() == 0 && t.nanos() == 0 ? std::string() : google::protobuf::util::TimeUtil::ToString(t);
  };
  row("id", job.id());
  row("name", job.name());
  row("labels", labels_text(job.labels()));
  row("state", state_name(job.state()));
  if (!job.sweep_id().empty())
    row("sweep", job.sweep_id() + ", point " + std::to_string(job.sweep_point()) + ": " +
                     point_text(job.point_values()));
  row("result of", job.result_of());
  row("failed attempts",
      std::to_string(job.attempts()) + " of at most " + std::to_string(job.max_attempts()));
  if (job.lost_workers() > 0)
    row("lost workers", std::to_string(job.lost_workers()) + " of at most " + std::to_string(job.max_lost_workers()) +
                            " (stopped heartbeating; requeued without counting as failed attempts)");
  row("worker", job.worker_id());
  if (job.releases() > 0)
    row("handed back", std::to_string(job.releases()) + (job.releases() == 1 ? " time" : " times") +
                           " by a stopping worker");
  if (job.has_checkpoint_step())
    row("checkpoint", formatted("step %llu (t = %.4g s), the next attempt resumes from it",
                                static_cast<unsigned long long>(job.checkpoint_step()), job.checkpoint_time()));
  row("submitted", time(job.submitted_at()));
  row("started", time(job.started_at()));
  row("finished", time(job.finished_at()));
  row("code version", job.code_version());
  row("scene hash", std::to_string(job.scene_hash()));  // in decimal, as the JSON mapping writes a fixed64
  if (job.result_size() > 0) row("result file", std::to_string(job.result_size()) + " bytes");
  if (job.progress().total_steps() > 0)
    row("progress", "step " + std::to_string(job.progress().step()) + " of " +
                        std::to_string(job.progress().total_steps()) + ": " + progress_text(job.progress()));
  if (job.state() == v1::FAILED)
    row("failure", v1::FailureKind_Name(job.failure().kind()) + ": " + indented(job.failure().message()));
  if (job.state() == v1::SUCCEEDED) out << "summary:\n" << summary::to_text(job.summary());
  out << "scene:\n";
  if (const std::string scene = scene::print_scene(job.scene()); !scene.empty())
    out << "  " << indented(scene) << '\n';
}

void run_show(const ClientOptions& client, const ShowOptions& options) {
  v1::GetJobRequest request;
  request.set_job_id(options.job);
  Connection connection(client);
  const v1::Job job = connection.call(&v1::Pipeflow::StubInterface::GetJob, request);
  switch (options.format) {
    case OutputFormat::table:
      print_for_people(std::cout, job);
      break;
    case OutputFormat::json:
      print_json(std::cout, job);
      break;
    case OutputFormat::csv:  // the job's row of `pipeflow jobs`
      print_jobs(std::cout, {job}, options.format);
      break;
  }
}
}  // namespace

void add_show_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<ShowOptions>();
  CLI::App* show = app.add_subcommand("show", "Show one job: its state, scene, summary or failure");
  show->add_option("job", options->job, "Job id, e.g. j42")->required();
  add_output_option(*show, options->format);
  show->callback([&client, options] { run_show(client, *options); });
}

}  // namespace pipeflow::client
