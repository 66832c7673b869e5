#include "job_attempt.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/fnv1a.h"
#include "dem/errors.h"
#include "pipeflow/v1/limits.h"
#include "runfile/checkpoint.h"
#include "scene/scene_preparation.h"
#include "stop_signals.h"

namespace pipeflow::worker {
namespace {

constexpr auto kCallTimeout = std::chrono::seconds(20);
constexpr auto kLongestUploadRetry = std::chrono::minutes(10);
constexpr std::size_t kChunkBytes = 1 << 20;
constexpr std::size_t kRowsPerCall = 500;
constexpr std::size_t kMaxUnsentRowBytes = std::size_t{64} << 20;
// A stopping worker's last calls, each: well within a batch system's grace (Slurm's KillWait is 30 s).
constexpr auto kStoppingCallTimeout = std::chrono::seconds(8);
constexpr auto kPeriodicCheckpointTimeout = std::chrono::minutes(5);

// Streams a file's bytes as consecutive chunks of `message` (its chunk field set by `chunk`), stopping
// when the stream closes; returns whether it stayed open, and the bytes sent with their FNV-1a digest.
struct SentFile {
  bool open = true;
  std::uint64_t size = 0, digest = kFnv1aOffsetBasis;
};
template <class Stream, class Message>
SentFile send_file(std::istream& in, Stream& stream, Message& message, v1::ResultChunk* (Message::*chunk)()) {
  SentFile sent;
  std::string buffer(kChunkBytes, '\0');
  while (sent.open && (in.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || in.gcount() > 0)) {
    const std::string_view piece(buffer.data(), static_cast<std::size_t>(in.gcount()));
    v1::ResultChunk& out = *(message.*chunk)();
    out.set_offset(sent.size);
    out.set_data(piece.data(), piece.size());
    sent.open = stream.Write(message);
    sent.size += piece.size();
    sent.digest = fnv1a64(piece, sent.digest);
  }
  return sent;
}

v1::UploadEnd failure(v1::FailureKind kind, const std::string& message) {
  v1::UploadEnd end;
  end.mutable_failure()->set_kind(kind);
  end.mutable_failure()->set_message(message.substr(0, v1::limits::kFailureMessageBytes));  // the server's limit
  return end;
}

}  // namespace

JobAttempt::JobAttempt(ServiceConnection& connection, v1::Assignment assignment, std::filesystem::path work_dir,
                       std::chrono::seconds checkpoint_interval, int threads)
    : connection_(connection), assignment_(std::move(assignment)), work_dir_(std::move(work_dir)),
      checkpoint_interval_(checkpoint_interval), threads_(threads) {}

void JobAttempt::log(spdlog::level::level_enum level, const std::string& line) {
  spdlog::log(level, "{}: {}", assignment_.job_id(), line);
}

bool JobAttempt::on_sample(std::uint64_t index, const dem::FlowSample& sample, const dem::FlowStatistics& statistics) {
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard lock(mutex_);
  progress_.set_step(sample.step);
  progress_.set_total_steps(total_steps_);
  progress_.set_simulated_time(sample.time);
  const double seconds = std::chrono::duration<double>(now - last_sample_wall_).count();
  if (sample.step > last_sample_step_ && seconds > 0)
    progress_.set_particle_steps_per_second(static_cast<double>(particles_) *
                                            static_cast<double>(sample.step - last_sample_step_) / seconds);
  last_sample_wall_ = now;
  last_sample_step_ = sample.step;
  progress_.set_kinetic_energy(sample.kinetic_translational + sample.kinetic_rotational);
  progress_.set_mass_flux(sample.mass_flux);
  progress_.set_jammed(statistics.jammed());
  if (const auto since = statistics.below_jam_speed_since()) progress_.set_below_jam_speed_since(*since);
  else progress_.clear_below_jam_speed_since();

  spdlog::trace("{}: sample {} at t = {:.6g} s", assignment_.job_id(), index, sample.time);
  if (index < rows_acknowledged_) return stop_ == Stop::none;  // the server has it (an earlier attempt's)
  v1::FieldRow& row = rows_.emplace_back();
  row.set_sample(index);
  row.set_time(sample.time);
  row.mutable_packing_fraction()->Add(sample.packing_fraction.begin(), sample.packing_fraction.end());
  row.mutable_slab_mass_flux()->Add(sample.slab_mass_flux.begin(), sample.slab_mass_flux.end());
  row_bytes_ += row.ByteSizeLong();
  while (row_bytes_ > kMaxUnsentRowBytes && rows_.size() > 1) {
    if (!rows_dropped_)
      log(spdlog::level::warn, "the server takes no rows: dropping the oldest unsent ones (the run file has them)");
    rows_dropped_ = true;
    row_bytes_ -= rows_.front().ByteSizeLong();
    rows_.pop_front();
  }
  return stop_ == Stop::none;
}

std::vector<v1::FieldRow> JobAttempt::unsent_rows(std::size_t most) {
  return {rows_.begin(), rows_.begin() + static_cast<std::ptrdiff_t>(std::min(most, rows_.size()))};
}

void JobAttempt::rows_taken(std::uint64_t next) {
  rows_acknowledged_ = next;
  while (!rows_.empty() && rows_.front().sample() < next) {
    row_bytes_ -= rows_.front().ByteSizeLong();
    rows_.pop_front();
  }
}

void JobAttempt::heartbeat() {
  v1::HeartbeatRequest request;
  request.set_job_id(assignment_.job_id());
  request.set_attempt_token(assignment_.attempt_token());
  {
    std::lock_guard lock(mutex_);
    *request.mutable_progress() = progress_;
  }
  v1::HeartbeatResponse response;
  const grpc::Status status = connection_.worker().Heartbeat(connection_.context(kCallTimeout).get(), request, &response);
  if (status.ok() && response.cancel()) {
    log(spdlog::level::info, "cancelled: stopping");
    stop_ = Stop::cancelled;
  } else if (!status.ok() && !is_transient(status)) {
    log(spdlog::level::err,
        "the server refused the heartbeat (" + status.error_message() + "): abandoning the attempt");
    stop_ = Stop::abandoned;
  } else if (!status.ok()) {
    log(spdlog::level::warn, "heartbeat failed (" + status.error_message() + "); running on and trying again");
  } else {
    log(spdlog::level::debug, "heartbeat at step " + std::to_string(request.progress().step()));
  }
}

void JobAttempt::send_rows() {
  std::vector<v1::UploadRequest> messages(1);
  messages[0].mutable_header()->set_job_id(assignment_.job_id());
  messages[0].mutable_header()->set_attempt_token(assignment_.attempt_token());
  {
    std::lock_guard lock(mutex_);
    for (v1::FieldRow& row : unsent_rows(kRowsPerCall)) *messages.emplace_back().mutable_field_row() = std::move(row);
  }
  if (messages.size() == 1) return;
  v1::UploadResponse response;
  auto context = connection_.context(kCallTimeout);
  auto stream = connection_.worker().Upload(context.get(), &response);
  for (const v1::UploadRequest& message : messages)
    if (!stream->Write(message)) break;
  stream->WritesDone();
  if (stream->Finish().ok()) {
    log(spdlog::level::debug, std::to_string(messages.size() - 1) + " rows sent");
    std::lock_guard lock(mutex_);
    rows_taken(response.rows_stored());
  }
}

void JobAttempt::report_until_done() {
  const auto interval = std::chrono::duration<double>(assignment_.heartbeat_interval());
  std::unique_lock lock(mutex_);
  while (!wake_reporter_.wait_for(lock, interval, [this] { return done_; })) {
    const bool rows_due = !run_over_;
    std::optional<v1::CheckpointEnd> checkpoint = std::exchange(checkpoint_to_upload_, std::nullopt);
    lock.unlock();
    heartbeat();
    if (stop_ == Stop::none && rows_due) send_rows();
    if (stop_ == Stop::none && checkpoint) upload_checkpoint(*checkpoint, kPeriodicCheckpointTimeout);
    lock.lock();
  }
}

RunPauses::Action JobAttempt::at_pause_point(const dem::Simulation&) {
  const auto now = std::chrono::steady_clock::now();
  if (stop_requested()) last_action_ = Action::pause;
  else if (checkpoint_interval_.count() > 0 && now >= next_checkpoint_) last_action_ = Action::checkpoint;
  else return Action::go_on;
  next_checkpoint_ = now + checkpoint_interval_;
  return last_action_;
}

void JobAttempt::checkpoint_written(const dem::Simulation& sim, const Written& written) {
  char note[120];
  std::snprintf(note, sizeof note, "checkpoint at step %lld written: %.3g MB in %.3g s",
                static_cast<long long>(sim.step()), static_cast<double>(written.bytes) / 1e6, written.seconds);
  log(spdlog::level::info, note);
  v1::CheckpointEnd end;
  end.set_size(written.bytes);
  end.set_step(static_cast<std::uint64_t>(sim.step()));
  end.set_simulated_time(sim.time());
  if (last_action_ == Action::pause) {  // the run thread uploads it itself, at once
    final_checkpoint_ = end;
    return;
  }
  std::lock_guard lock(mutex_);
  checkpoint_to_upload_ = end;  // a newer one replaces one not yet sent
}

bool JobAttempt::upload_checkpoint(const v1::CheckpointEnd& end, std::chrono::milliseconds timeout) {
  v1::CheckpointReceipt receipt;
  auto context = connection_.context(timeout);
  auto stream = connection_.worker().UploadCheckpoint(context.get(), &receipt);
  v1::CheckpointUpload message;
  message.mutable_header()->set_job_id(assignment_.job_id());
  message.mutable_header()->set_attempt_token(assignment_.attempt_token());
  // Opened once: a newer checkpoint renamed over the file meanwhile leaves this one whole.
  std::ifstream in(checkpoint_file_, std::ios::binary);
  SentFile file;
  if (stream->Write(message)) file = send_file(in, *stream, message, &v1::CheckpointUpload::mutable_chunk);
  if (file.open && file.size != end.size()) {  // a short read must not store a truncated checkpoint
    context->TryCancel();
    stream->Finish();
    log(spdlog::level::err, "cannot read all of " + checkpoint_file_.string() + "; the checkpoint is not uploaded");
    return false;
  }
  v1::CheckpointEnd sent = end;
  sent.set_size(file.size);
  sent.set_digest(file.digest);
  *message.mutable_end() = sent;
  if (file.open) stream->Write(message);
  stream->WritesDone();
  const grpc::Status status = stream->Finish();
  if (!status.ok()) {
    log(spdlog::level::warn,
        "checkpoint at step " + std::to_string(end.step()) + " not stored (" + status.error_message() + ")");
    return false;
  }
  log(spdlog::level::info,
      "checkpoint at step " + std::to_string(end.step()) + " stored (" + std::to_string(file.size) + " bytes)");
  return true;
}

bool JobAttempt::fetch_checkpoint(const std::filesystem::path& file) {
  v1::GetCheckpointRequest request;
  request.set_job_id(assignment_.job_id());
  request.set_attempt_token(assignment_.attempt_token());
  auto context = connection_.context(std::chrono::minutes(5));
  auto stream = connection_.worker().GetCheckpoint(context.get(), request);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  std::uint64_t received = 0;
  v1::ResultChunk chunk;
  while (stream->Read(&chunk)) {
    if (chunk.offset() != received) break;
    out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    received += chunk.data().size();
  }
  const grpc::Status status = stream->Finish();
  out.close();
  if (!status.ok() || !out || received != assignment_.checkpoint_size()) {
    log(spdlog::level::warn,
        "cannot fetch the checkpoint (" + (status.ok() ? "it came incomplete" : status.error_message()) +
        "): starting from the beginning");
    return false;
  }
  log(spdlog::level::info, "resuming from the checkpoint at step " + std::to_string(assignment_.checkpoint_step()));
  return true;
}

void JobAttempt::release(const std::string& reason) {
  v1::ReleaseRequest request;
  request.set_job_id(assignment_.job_id());
  request.set_attempt_token(assignment_.attempt_token());
  request.set_reason(reason);
  v1::ReleaseResponse response;
  const grpc::Status status =
      connection_.worker().Release(connection_.context(kStoppingCallTimeout).get(), request, &response);
  if (status.ok()) {
    log(spdlog::level::info, "handed back to the queue");
  } else {
    log(spdlog::level::warn,
        "cannot hand the job back (" + status.error_message() + "): it is requeued when its lease ends");
  }
}

void JobAttempt::upload_outcome(const v1::UploadEnd& end, const std::filesystem::path* file) {
  const auto give_up_at = std::chrono::steady_clock::now() + kLongestUploadRetry;
  for (auto pause = std::chrono::seconds(1);; pause = std::min(pause * 2, std::chrono::seconds(10))) {
    v1::UploadResponse response;
    auto context = connection_.context(std::chrono::minutes(5));
    auto stream = connection_.worker().Upload(context.get(), &response);
    v1::UploadRequest message;
    message.mutable_header()->set_job_id(assignment_.job_id());
    message.mutable_header()->set_attempt_token(assignment_.attempt_token());
    bool open = stream->Write(message);
    {
      std::lock_guard lock(mutex_);
      message.Clear();
      *message.mutable_progress() = progress_;
      open = open && stream->Write(message);
      for (auto row = rows_.begin(); open && row != rows_.end(); ++row) {
        *message.mutable_field_row() = *row;
        open = stream->Write(message);
      }
    }
    v1::UploadEnd sent_end = end;
    if (file != nullptr && open) {
      std::ifstream in(*file, std::ios::binary);
      const SentFile sent = send_file(in, *stream, message, &v1::UploadRequest::mutable_result_chunk);
      open = sent.open;
      std::error_code error;
      if (open && sent.size != std::filesystem::file_size(*file, error)) {
        // A short read must not commit a truncated file: the call is dropped, and the job goes to
        // another attempt when this one's lease lapses.
        context->TryCancel();
        stream->Finish();
        log(spdlog::level::err, "cannot read all of " + file->string() + "; the result is not uploaded");
        return;
      }
      sent_end.set_result_size(sent.size);
      sent_end.set_result_digest(sent.digest);
    }
    message.Clear();
    *message.mutable_end() = sent_end;
    if (open) stream->Write(message);
    stream->WritesDone();
    const grpc::Status status = stream->Finish();
    if (status.ok()) {
      log(spdlog::level::info, end.has_summary() ? "result uploaded" : "failure reported: " + end.failure().message());
      return;
    }
    if (status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED && file != nullptr) {
      // A file over the server's limit: the job fails rather than running again and again.
      log(spdlog::level::err,
          "the server refused the result file (" + status.error_message() + "): reporting a failure");
      upload_outcome(failure(v1::WORKER_ERROR, "the server refused the result file: " + status.error_message()), nullptr);
      return;
    }
    if (!is_transient(status) || std::chrono::steady_clock::now() > give_up_at) {
      log(spdlog::level::err, "the server refused the result (" + status.error_message() + "): dropping it");
      return;
    }
    log(spdlog::level::warn,
        "upload failed (" + status.error_message() + "); trying again in " + std::to_string(pause.count()) + " s");
    std::this_thread::sleep_for(pause);
  }
}

bool JobAttempt::execute() {
  // The attempt's own names: another attempt at the same job may run in this process meanwhile.
  const std::string stem = assignment_.job_id() + "-" + assignment_.attempt_token().substr(0, 16);
  const Files files{work_dir_ / (stem + ".h5"), work_dir_ / (stem + ".resume.h5"),
                    work_dir_ / (stem + ".checkpoint.h5")};
  bool finished = true;
  try {
    finished = run_and_upload(files);
  } catch (const std::exception& e) {
    log(spdlog::level::err, std::string("the attempt failed on this machine: ") + e.what());
  }
  std::error_code ignored;
  for (const std::filesystem::path& file : {files.output, partial_output_path(files.output), files.resume,
                                            files.checkpoint, std::filesystem::path(files.checkpoint.string() + ".partial")})
    std::filesystem::remove(file, ignored);
  return finished;
}

bool JobAttempt::run_and_upload(const Files& files) {
  std::optional<scene::PreparedScene> prepared;
  try {
    prepared.emplace(scene::prepare_resolved(assignment_.scene(), assignment_.resolved_scene()));
  } catch (const scene::SceneError& e) {
    upload_outcome(failure(v1::BAD_SCENE, e.what()), nullptr);
    return true;
  }
  std::filesystem::create_directories(work_dir_);
  total_steps_ = prepared->derived.total_steps;
  particles_ = static_cast<std::int64_t>(prepared->derived.particles);
  last_sample_wall_ = std::chrono::steady_clock::now();
  next_checkpoint_ = last_sample_wall_ + checkpoint_interval_;
  checkpoint_file_ = files.checkpoint;

  // The reporter heartbeats until the upload is over, so that the lease holds while the file goes.
  std::thread reporter([this] { report_until_done(); });
  struct JoinReporter {
    JobAttempt& attempt;
    std::thread& reporter;
    ~JoinReporter() {
      {
        std::lock_guard lock(attempt.mutex_);
        attempt.done_ = true;
      }
      attempt.wake_reporter_.notify_all();
      reporter.join();
    }
  } join_reporter{*this, reporter};

  const bool resuming = assignment_.checkpoint_size() > 0 && fetch_checkpoint(files.resume);
  log(spdlog::level::info,
      std::string(resuming ? "running on: " : "running: ") + std::to_string(total_steps_) + " steps");
  LocalRunOptions options;
  options.output = files.output;
  options.monitor = this;
  options.pauses = this;
  options.checkpoint = files.checkpoint;
  options.threads = threads_;
  if (resuming) options.resume = files.resume;

  v1::UploadEnd end;
  std::optional<std::filesystem::path> file;
  try {
    std::optional<v1::RunSummary> summary;
    try {
      summary = run_local(*prepared, options);
    } catch (const runfile::CheckpointError& e) {
      if (!options.resume) throw;
      log(spdlog::level::warn, std::string("cannot resume (") + e.what() + "): starting from the beginning");
      options.resume.reset();
      summary = run_local(*prepared, options);
    }
    if (!summary) {
      // Stopped by a signal: the state goes to the server, the job back to the queue.
      if (!final_checkpoint_ || !upload_checkpoint(*final_checkpoint_, kStoppingCallTimeout))
        log(spdlog::level::warn,
            "the checkpoint did not reach the server: the next attempt starts from the last one it holds");
      release("the worker was stopped by a signal");
      return false;
    }
    *end.mutable_summary() = *summary;
    file = files.output;
  } catch (const scene::SceneError& e) {
    end = failure(v1::BAD_SCENE, e.what());
  } catch (const dem::InstabilityError& e) {
    end = failure(v1::UNSTABLE, e.what());
    std::error_code error;
    if (std::filesystem::exists(partial_output_path(files.output), error)) file = partial_output_path(files.output);
  } catch (const std::exception& e) {
    end = failure(v1::WORKER_ERROR, e.what());
  }
  {
    std::lock_guard lock(mutex_);
    run_over_ = true;  // the remaining rows go with the outcome
  }
  if (stop_ == Stop::none) {
    upload_outcome(end, file ? &*file : nullptr);
  } else {
    log(spdlog::level::info,
        stop_ == Stop::cancelled ? "stopped: the job was cancelled" : "stopped: the attempt was abandoned");
  }
  return true;
}

}  // namespace pipeflow::worker
