#include "tradeoff_run.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <string>
#include <thread>

#include "errors.h"
#include "result_download.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"

namespace pipeflow::client::tradeoff {
namespace {

// The jobs of one setting.
struct SettingJobs {
  Setting setting;
  std::vector<std::string> flow;  // one per seed
  std::string collision, elastic_collision;
};

// Submits each distinct scene once; returns its job's id.
class Submitter {
 public:
  explicit Submitter(Connection& connection) : connection_(connection) {}

  v1::Job submit(const v1::Scene& scene) {
    v1::SubmitRequest request;
    *request.mutable_scene() = scene;
    v1::Job job = connection_.call(&v1::Pipeflow::StubInterface::Submit, request).job();
    submitted_.emplace(scene.SerializeAsString(), job.id());
    return job;
  }
  std::string id(const v1::Scene& scene) {
    const auto it = submitted_.find(scene.SerializeAsString());
    return it != submitted_.end() ? it->second : submit(scene).id();
  }

 private:
  Connection& connection_;
  std::map<std::string, std::string> submitted_;  // by the scene's serialization (one process: stable)
};

bool finished(const v1::Job& job) {
  return job.state() == v1::SUCCEEDED || job.state() == v1::FAILED || job.state() == v1::CANCELLED;
}

// Every job until all have finished, polled each second; a finished job is not asked for again.
std::map<std::string, v1::Job> wait_for(Connection& connection, const std::vector<std::string>& ids,
                                        Progress progress, const std::function<void(const Progress&)>& report) {
  std::map<std::string, v1::Job> jobs;
  for (;;) {
    progress.finished = progress.running = 0;
    for (const std::string& id : ids) {
      auto it = jobs.find(id);
      if (it == jobs.end() || !finished(it->second)) {
        v1::GetJobRequest request;
        request.set_job_id(id);
        jobs[id] = connection.call(&v1::Pipeflow::StubInterface::GetJob, request);
      }
      progress.finished += finished(jobs[id]);
      progress.running += jobs[id].state() == v1::RUNNING;
    }
    report(progress);
    if (progress.finished == ids.size()) return jobs;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
}

std::string failure_text(const v1::Job& job) {
  if (job.state() == v1::CANCELLED) return "cancelled";
  return v1::FailureKind_Name(job.failure().kind()) + ": " + job.failure().message();
}

// e of each pair of a collision job, from the velocities of its run file's last snapshot; each job's
// file is fetched once, however many settings share it (the skins share the reference's).
class CollisionResults {
 public:
  explicit CollisionResults(Connection& connection) : connection_(connection) {}

  const std::vector<double>& restitutions(const std::string& job) {
    if (const auto known = restitutions_.find(job); known != restitutions_.end()) return known->second;
    const FetchedResult file(connection_, job);
    const auto velocity = runfile::RunFile(file.path()).read(runfile::snapshot(runfile::kVelocity).value());
    if (velocity.shape.size() != 3 || velocity.shape[0] == 0 || velocity.shape[2] != 3)
      throw ClientError(ExitCode::other, "the collision " + job + " has no velocities of T x N x 3");
    const std::size_t frame = velocity.shape[1] * 3;
    return restitutions_[job] = tradeoff::restitutions(std::span(velocity.values).last(frame));
  }

 private:
  Connection& connection_;
  std::map<std::string, std::vector<double>> restitutions_;
};

Measured measure(CollisionResults& collisions, const SettingJobs& setting, const std::map<std::string, v1::Job>& jobs) {
  Measured m;
  m.setting = setting.setting;
  for (const std::string& id : setting.flow) {
    const v1::Job& job = jobs.at(id);
    if (job.state() == v1::SUCCEEDED) {
      m.runs.push_back(job.summary());
      m.timestep = job.summary().timestep();
    } else if (m.failure.empty()) {
      m.failure = id + " " + failure_text(job);
    }
  }
  for (const auto& [id, restitutions] : {std::pair{setting.collision, &m.restitutions},
                                          std::pair{setting.elastic_collision, &m.elastic_restitutions}}) {
    if (const v1::Job& job = jobs.at(id); job.state() == v1::SUCCEEDED)
      *restitutions = collisions.restitutions(id);
    else if (m.failure.empty())
      m.failure = id + " (collisions) " + failure_text(job);
  }
  return m;
}

}  // namespace

std::vector<Measured> run_settings(Connection& connection, const v1::Scene& reference, unsigned seeds,
                                   const std::function<void(const Progress&)>& progress) {
  const std::uint64_t first_seed = reference.has_seed() ? reference.seed() : 1;
  Submitter submitter(connection);
  // The reference's resolved scene (from its first job) gives the values a setting changes.
  v1::Scene first = reference;
  first.set_seed(first_seed);
  const v1::Job first_job = submitter.submit(first);
  const v1::Scene& resolved = first_job.resolved_scene();
  const double diameter = resolved.particles().diameter();

  std::vector<SettingJobs> plan;
  std::vector<std::string> ids;
  for (const Setting& setting : settings()) {
    SettingJobs jobs{setting, {}, {}, {}};
    const v1::Scene scene = apply(setting, reference, resolved);
    for (unsigned k = 0; k < seeds; ++k) {
      v1::Scene seeded = scene;
      seeded.set_seed(first_seed + k);
      jobs.flow.push_back(submitter.id(seeded));
    }
    jobs.collision = submitter.id(head_on_collisions(scene, diameter));
    jobs.elastic_collision = submitter.id(head_on_collisions(scene, diameter, 1.0));
    for (const std::string& id : jobs.flow) ids.push_back(id);
    ids.insert(ids.end(), {jobs.collision, jobs.elastic_collision});
    plan.push_back(std::move(jobs));
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());

  const auto jobs = wait_for(connection, ids, {.settings = plan.size(), .jobs = ids.size()}, progress);
  std::vector<Measured> measured;
  CollisionResults collisions(connection);
  for (const SettingJobs& setting : plan) measured.push_back(measure(collisions, setting, jobs));
  return measured;
}

}  // namespace pipeflow::client::tradeoff
