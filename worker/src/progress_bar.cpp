#include "progress_bar.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/clock_time.h"

namespace pipeflow::worker {

namespace {
using Clock = std::chrono::steady_clock;

// The loop calls the bar about every this many particle-steps (a few hundredths of a second of work)
// and at least a hundred times per run, so that every tenth is reported on time.
constexpr double kParticleStepsPerCall = 2e5;
constexpr auto kRedrawEvery = std::chrono::milliseconds(200);
constexpr int kBarWidth = 24;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

ProgressBar::ProgressBar(std::ostream& out, bool interactive, const dem::Simulation& sim)
    : out_(out), interactive_(interactive) {
  const std::int64_t total = sim.derived().total_steps;
  const auto by_work = static_cast<std::int64_t>(kParticleStepsPerCall /
                                                 static_cast<double>(std::max<std::size_t>(1, sim.size())));
  interval_ = std::max<std::int64_t>(1, std::min(by_work, total / 100));
}

void ProgressBar::start(const dem::Simulation& sim) {
  started_ = last_drawn_ = Clock::now();
  first_step_ = sim.step();
}

bool ProgressBar::observe(const dem::Simulation& sim) {
  const std::int64_t total = std::max<std::int64_t>(1, sim.derived().total_steps);
  const int tenths = static_cast<int>(10 * sim.step() / total);
  if (interactive_ ? Clock::now() - last_drawn_ >= kRedrawEvery : tenths > tenths_shown_) {
    draw(sim);
    tenths_shown_ = tenths;
  }
  return true;
}

void ProgressBar::finish(const dem::Simulation& sim) {
  if (interactive_ || sim.step() != last_drawn_step_) draw(sim);
  if (interactive_) out_ << '\n';
  out_.flush();
}

void ProgressBar::draw(const dem::Simulation& sim) {
  const dem::Derived& d = sim.derived();
  const double fraction =
      std::clamp(static_cast<double>(sim.step()) / std::max<std::int64_t>(1, d.total_steps), 0.0, 1.0);
  const double elapsed = seconds_since(started_);
  const double steps_done = static_cast<double>(sim.step() - first_step_);
  const double steps_per_second = elapsed > 0 ? steps_done / elapsed : 0;
  const double eta = steps_per_second > 0 ? (d.total_steps - sim.step()) / steps_per_second : 0;
  const int filled = static_cast<int>(fraction * kBarWidth);

  char line[200];
  std::snprintf(line, sizeof line, "%3d%% [%s%s] t = %.4g / %.4g s  %.3g particle-steps/s  ETA %s",
                static_cast<int>(100 * fraction), std::string(filled, '#').c_str(),
                std::string(kBarWidth - filled, '.').c_str(), sim.time(), d.total_steps * d.timestep,
                steps_per_second * static_cast<double>(sim.size()),
                steps_done > 0 ? clock_time(eta).c_str() : "--:--:--");
  // On a terminal: back to the line start, then clear to its end.
  if (interactive_)
    out_ << '\r' << line << "\x1b[K" << std::flush;
  else
    out_ << line << '\n';
  last_drawn_ = Clock::now();
  last_drawn_step_ = sim.step();
}

}  // namespace pipeflow::worker
