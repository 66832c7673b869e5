#include "dem/team.h"

#include <algorithm>
#include <cmath>
#include <utility>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "dem/simulation_state.h"

namespace pipeflow::dem {

namespace {

// A spinning thread's hint to the core that it waits (x86's pause; elsewhere nothing).
void pause_while_spinning() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

}  // namespace

void Meeting::wait(int threads) {
  const unsigned round = round_.load(std::memory_order_acquire);
  if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == static_cast<unsigned>(threads)) {
    // The last to arrive: the others read the new round only after the count is back to zero.
    arrived_.store(0, std::memory_order_relaxed);
    round_.store(round + 1, std::memory_order_release);
    round_.notify_all();  // no system call while nobody sleeps
    return;
  }
  for (int spin = 0; spin < kSpins; ++spin) {
    if (round_.load(std::memory_order_acquire) != round) return;
    pause_while_spinning();
  }
  while (round_.load(std::memory_order_acquire) == round) round_.wait(round, std::memory_order_acquire);
}

bool TeamPlan::stale(const SimulationState& s) const {
  return builds_ != s.neighbors.builds() || threads_ != s.threads || bodies_ != s.x.size();
}

double TeamPlan::body_work(const SimulationState& s, int body) {
  const auto& entries = s.neighbors.entries();
  const auto& beads = s.bead_lists[body].entries;
  const int first = s.neighbors.begin(body), end = s.neighbors.begin(body + 1);
  int touching = s.wall_contacts[body].touching;
  for (int e = first; e < end; ++e) touching += entries[e].touching;
  for (const NeighborList::Entry& bead : beads) touching += bead.touching;
  return 2 + (end - first) + static_cast<double>(beads.size()) + kContactWork * touching;
}

void TeamPlan::measure_paces() {
  double sum = 0;
  int measured = 0;
  for (const Timing& t : timing_) {
    if (t.work == 0) continue;  // a thread timed without work: no chunks
    if (t.seconds < kMinTimed) return;
    sum += t.seconds / t.work;
    ++measured;
  }
  if (measured == 0) return;
  const double mean = sum / measured;
  for (Timing& t : timing_) {
    // Half way to the measure, geometrically: a measure of a millisecond is noisy, and a cut moved by
    // all of it swung the next measure as far the other way. Within 4 times the mean either way, so that
    // one descheduled interval leaves every thread some work.
    if (t.work > 0) t.pace = std::clamp(std::sqrt(t.pace * (t.seconds / t.work / mean)), 0.25, 4.0);
    t.seconds = t.work = 0;
  }
}

void TeamPlan::plan(const SimulationState& s) {
  const std::size_t chunks = s.chunks(), threads = static_cast<std::size_t>(s.threads);
  const auto& entries = s.neighbors.entries();
  if (threads_ == s.threads && timing_.size() == threads) {
    measure_paces();
  } else {
    timing_.assign(threads, {});
  }
  std::vector<double> work(chunks + 1, 0);
  for (std::size_t chunk = 0; chunk < chunks; ++chunk) {
    double sum = 0;
    for (int i = s.chunk_begin(chunk); i < s.chunk_end(chunk); ++i) sum += body_work(s, i);
    work[chunk + 1] = work[chunk] + sum;
  }
  // Each thread's part of the counted work in inverse proportion to its pace.
  double speed = 0;
  for (const Timing& t : timing_) speed += 1 / t.pace;
  split_.assign(threads + 1, chunks);
  split_[0] = 0;
  double before = 0;
  for (std::size_t k = 1; k < threads; ++k) {
    before += 1 / timing_[k - 1].pace;
    // At the chunk's edge nearest the target: a chunk is some 3 % of the work of 2,300 bodies.
    const double target = work[chunks] * before / speed;
    std::size_t at = static_cast<std::size_t>(std::lower_bound(work.begin(), work.end(), target) - work.begin());
    if (at > 0 && (at > chunks || target - work[at - 1] < work[at] - target)) --at;
    split_[k] = std::clamp(at, split_[k - 1], chunks);
  }
  for (std::size_t k = 0; k < threads; ++k) timing_[k].share_work = work[split_[k + 1]] - work[split_[k]];
  end_body_.resize(threads);
  for (std::size_t k = 0; k < threads; ++k)
    end_body_[k] = split_[k + 1] == chunks ? static_cast<int>(s.x.size()) : s.chunk_begin(split_[k + 1]);

  // Listed pairs are in order of their first body, so each thread's own boundary pairs come together.
  pairs_.clear();
  deferred_.clear();
  outgoing_begin_.assign(threads + 1, 0);
  deferred_begin_.assign(threads + 1, 0);
  for (std::size_t k = 0; k < threads; ++k) {
    outgoing_begin_[k] = static_cast<int>(pairs_.size());
    deferred_begin_[k] = static_cast<int>(deferred_.size());
    const int begin_body = k == 0 ? 0 : end_body_[k - 1];
    for (int i = begin_body; i < end_body_[k]; ++i) {
      const std::size_t before = pairs_.size();
      for (int e = s.neighbors.begin(i); e < s.neighbors.begin(i + 1); ++e)
        if (entries[e].j >= end_body_[k])
          pairs_.push_back({e, i, entries[e].j, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()}});
      if (pairs_.size() > before) deferred_.push_back({i});
    }
  }
  outgoing_begin_[threads] = static_cast<int>(pairs_.size());
  deferred_begin_[threads] = static_cast<int>(deferred_.size());

  // Each thread's incoming pairs by second body; the stable sort keeps them by entry within a body.
  incoming_begin_.assign(threads + 1, 0);
  const auto owner = [&](int body) {
    return static_cast<std::size_t>(std::upper_bound(end_body_.begin(), end_body_.end(), body) - end_body_.begin());
  };
  for (const BoundaryPair& p : pairs_) ++incoming_begin_[owner(p.second) + 1];
  for (std::size_t k = 0; k < threads; ++k) incoming_begin_[k + 1] += incoming_begin_[k];
  incoming_.resize(pairs_.size());
  std::vector<int> next(incoming_begin_.begin(), incoming_begin_.end() - 1);
  for (std::size_t q = 0; q < pairs_.size(); ++q) incoming_[next[owner(pairs_[q].second)]++] = static_cast<int>(q);
  for (std::size_t k = 0; k < threads; ++k)
    std::stable_sort(incoming_.begin() + incoming_begin_[k], incoming_.begin() + incoming_begin_[k + 1],
                     [&](int a, int b) { return pairs_[a].second < pairs_[b].second; });

  builds_ = s.neighbors.builds();
  threads_ = s.threads;
  bodies_ = s.x.size();
}

TeamShare TeamPlan::share(int thread) {
  const auto k = static_cast<std::size_t>(thread);
  auto part = [k](auto& values, const std::vector<int>& begin) {
    return std::span(values.data() + begin[k], static_cast<std::size_t>(begin[k + 1] - begin[k]));
  };
  return {split_[k],
          split_[k + 1],
          end_body_[k],
          part(pairs_, outgoing_begin_),
          part(std::as_const(incoming_), incoming_begin_),
          part(deferred_, deferred_begin_)};
}

TeamShare whole_run(const SimulationState& s) { return {0, s.chunks(), static_cast<int>(s.x.size()), {}, {}, {}}; }

}  // namespace pipeflow::dem
