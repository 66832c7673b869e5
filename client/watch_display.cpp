#include "watch_display.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>

#include "common/clock_time.h"
#include "job_table.h"
#include "output.h"

namespace pipeflow::client {

namespace {
constexpr auto kLogInterval = std::chrono::seconds(5);
constexpr int kBarWidth = 12;
constexpr std::size_t kMostLines = 20;  // running jobs beyond are counted, not drawn, to fit a screen

// A running job's progress, and its time left once watch has seen the rate.
std::string running_text(const v1::Job& job, const WatchedJobs& watched) {
  std::string text = progress_text(job.progress());
  if (const auto left = watched.seconds_left(job)) text += ", ETA " + clock_time(*left);
  return text;
}

// "j42 succeeded: Q = 0.006881 kg/s": the job's state and what matters in it.
std::string job_line(const v1::Job& job, const WatchedJobs& watched) {
  std::string line = job.id() + " " + state_name(job.state());
  switch (job.state()) {
    case v1::RUNNING:
      return line + ": " + running_text(job, watched);
    case v1::SUCCEEDED:
      if (const auto q = mass_flux(job)) line += formatted(": Q = %.4g kg/s", *q);
      if (job.summary().has_jam_time()) line += formatted(", jammed at t = %.4g s", job.summary().jam_time());
      return line;
    case v1::FAILED: {
      const std::string& message = job.failure().message();
      return line + ": " + v1::FailureKind_Name(job.failure().kind()) + ": " +
             message.substr(0, message.find('\n'));
    }
    default:
      return line;
  }
}

std::string bar_line(const v1::Job& job, const WatchedJobs& watched) {
  const double fraction = percent_done(job.progress()).value_or(0) / 100;
  const int filled = std::clamp(static_cast<int>(fraction * kBarWidth), 0, kBarWidth);
  return job.id() + " [" + std::string(filled, '#') + std::string(kBarWidth - filled, '.') + "] " +
         running_text(job, watched);
}

// A line that wraps would break the redraw, which moves up one line per line drawn.
std::string fitted(std::string line) {
  winsize size{};
  const std::size_t width =
      ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 1 ? size.ws_col : 80;
  std::size_t end = 0, columns = 0;
  while (end < line.size() && columns < width - 1) {
    ++end;
    while (end < line.size() && (static_cast<unsigned char>(line[end]) & 0xC0) == 0x80) ++end;  // UTF-8 tail
    ++columns;
  }
  line.resize(end);
  return line;
}
}  // namespace

std::optional<double> seconds_left(const ProgressSample& first, const ProgressSample& latest,
                                   std::uint64_t total_steps) {
  const double gained = latest.simulated_time - first.simulated_time;
  const double wall = std::chrono::duration<double>(latest.at - first.at).count();
  if (!(gained > 0) || !(wall > 0) || latest.step == 0 || total_steps < latest.step) return std::nullopt;
  const double end_time = latest.simulated_time * static_cast<double>(total_steps) / static_cast<double>(latest.step);
  return (end_time - latest.simulated_time) * wall / gained;
}

void WatchedJobs::apply(const v1::WatchEvent& event, WatchClock::time_point received) {
  for (const v1::Job& job : event.jobs()) {
    const auto [position, added] = index_.try_emplace(job.id(), jobs_.size());
    if (added)
      jobs_.push_back(job);
    else
      jobs_[position->second] = job;
    sample_progress(job, received);
  }
  if (event.has_counts()) counts_ = event.counts();
}

void WatchedJobs::sample_progress(const v1::Job& job, WatchClock::time_point received) {
  if (job.state() != v1::RUNNING) {
    progress_.erase(job.id());
    return;
  }
  const ProgressSample sample{received, job.progress().simulated_time(), job.progress().step()};
  const auto [samples, added] = progress_.try_emplace(job.id(), sample, sample);
  auto& [first, latest] = samples->second;
  // A new attempt (from the start or a checkpoint) goes back in time: its rate starts over.
  if (!added && sample.step < latest.step) first = sample;
  if (!added && sample.step != latest.step) latest = sample;
}

std::optional<double> WatchedJobs::seconds_left(const v1::Job& job) const {
  const auto samples = progress_.find(job.id());
  if (samples == progress_.end()) return std::nullopt;
  return client::seconds_left(samples->second.first, samples->second.second, job.progress().total_steps());
}

WatchDisplay::WatchDisplay(std::ostream& out, bool interactive, const WatchedJobs& watched)
    : out_(out), interactive_(interactive), watched_(watched) {}

void WatchDisplay::update() {
  if (interactive_)
    redraw();
  else if (!last_logged_ || WatchClock::now() - *last_logged_ >= kLogInterval)
    log_changes();
}

void WatchDisplay::note(const std::string& line) {
  if (interactive_) erase();
  out_ << line << '\n';
  if (interactive_) redraw();
  out_.flush();
}

void WatchDisplay::finish() {
  if (interactive_)
    redraw();
  else
    log_changes();
}

void WatchDisplay::redraw() {
  // A sweep: its counts and its running jobs. One job: its line, with a bar while it runs.
  const auto& counts = watched_.counts();
  std::vector<std::string> lines;
  if (counts) lines.push_back(counts_text(*counts, /*omit_empty=*/false));
  std::size_t bars_left_out = 0;
  for (const v1::Job& job : watched_.jobs()) {
    if (job.state() != v1::RUNNING) {
      if (!counts) lines.push_back(job_line(job, watched_));
    } else if (lines.size() < kMostLines) {
      lines.push_back(bar_line(job, watched_));
    } else {
      ++bars_left_out;
    }
  }
  if (bars_left_out > 0) lines.push_back("... and " + std::to_string(bars_left_out) + " more running");
  erase();
  for (const std::string& line : lines) out_ << fitted(line) << '\n';
  lines_drawn_ = static_cast<int>(lines.size());
  out_.flush();
}

void WatchDisplay::erase() {
  // Up to the first line drawn, then clear to the end of the screen.
  if (lines_drawn_ > 0) out_ << "\r\x1b[" << lines_drawn_ << "A\x1b[J";
  lines_drawn_ = 0;
}

void WatchDisplay::log_changes() {
  const auto& counts = watched_.counts();
  if (counts) {
    std::string line = counts_text(*counts, /*omit_empty=*/false);
    if (line != counts_logged_) {
      out_ << line << '\n';
      counts_logged_ = std::move(line);
    }
  }
  for (const v1::Job& job : watched_.jobs()) {
    if (counts && job.state() == v1::QUEUED) continue;  // a sweep's queued jobs are in its counts
    std::string line = job_line(job, watched_);
    if (std::string& logged = lines_logged_[job.id()]; line != logged) {
      out_ << line << '\n';
      logged = std::move(line);
    }
  }
  last_logged_ = WatchClock::now();
  out_.flush();
}

}  // namespace pipeflow::client
