#include "live_view.h"

namespace pipeflow::server {

LiveView::LiveView(LiveRowLimits limits) : limits_(limits) {}

void LiveView::start_attempt(JobId job) {
  std::lock_guard lock(mutex_);
  jobs_[job].progress = v1::Progress();
  std::erase(finished_, job);  // a retried job's rows are needed again
}

void LiveView::set_progress(JobId job, const v1::Progress& progress) {
  std::lock_guard lock(mutex_);
  jobs_[job].progress = progress;
}

void LiveView::drop_oldest(Entry& entry) {
  const std::size_t size = entry.rows.front().ByteSizeLong();
  entry.bytes -= size;
  bytes_ -= size;
  entry.rows.pop_front();
}

std::uint64_t LiveView::add_row(JobId job, const v1::FieldRow& row) {
  std::lock_guard lock(mutex_);
  Entry& entry = jobs_[job];
  if (row.sample() < entry.next) return entry.next;
  if (row.sample() > entry.next)  // the window starts again at this row
    while (!entry.rows.empty()) drop_oldest(entry);
  const std::size_t size = row.ByteSizeLong();
  entry.rows.push_back(row);
  entry.bytes += size;
  bytes_ += size;
  entry.next = row.sample() + 1;
  while (entry.bytes > limits_.bytes_per_job && !entry.rows.empty()) drop_oldest(entry);
  for (const JobId finished : finished_) {
    if (bytes_ <= limits_.bytes_total) break;
    if (const auto old = jobs_.find(finished); old != jobs_.end())
      while (!old->second.rows.empty() && bytes_ > limits_.bytes_total) drop_oldest(old->second);
  }
  while (bytes_ > limits_.bytes_total && !entry.rows.empty()) drop_oldest(entry);
  return entry.next;
}

void LiveView::finish(JobId job) {
  std::lock_guard lock(mutex_);
  std::erase(finished_, job);  // a job retried and finished again is counted from its latest end
  finished_.push_back(job);
  if (finished_.size() <= kKeptFinished) return;
  if (const auto entry = jobs_.find(finished_.front()); entry != jobs_.end()) {
    while (!entry->second.rows.empty()) drop_oldest(entry->second);
    entry->second.rows.shrink_to_fit();
  }
  finished_.pop_front();
}

std::optional<v1::Progress> LiveView::progress(JobId job) const {
  std::lock_guard lock(mutex_);
  const auto entry = jobs_.find(job);
  if (entry == jobs_.end()) return std::nullopt;
  return entry->second.progress;
}

LiveView::HeldRows LiveView::rows_from(JobId job, std::uint64_t from) const {
  std::lock_guard lock(mutex_);
  const auto entry = jobs_.find(job);
  if (entry == jobs_.end()) return {};
  const std::deque<v1::FieldRow>& rows = entry->second.rows;
  const std::uint64_t oldest = rows.empty() ? entry->second.next : rows.front().sample();
  const std::uint64_t skip = from > oldest ? from - oldest : 0;
  if (skip >= rows.size()) return {entry->second.next, {}};
  return {oldest + skip, {rows.begin() + static_cast<std::ptrdiff_t>(skip), rows.end()}};
}

std::size_t LiveView::bytes() const {
  std::lock_guard lock(mutex_);
  return bytes_;
}

}  // namespace pipeflow::server
