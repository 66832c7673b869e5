#include "live_view.h"

namespace pipeflow::server {

void LiveView::start_attempt(JobId job) {
  std::lock_guard lock(mutex_);
  jobs_[job].progress = v1::Progress();
  std::erase(finished_, job);  // a retried job's rows are needed again
}

void LiveView::set_progress(JobId job, const v1::Progress& progress) {
  std::lock_guard lock(mutex_);
  jobs_[job].progress = progress;
}

std::uint64_t LiveView::add_row(JobId job, const v1::FieldRow& row) {
  std::lock_guard lock(mutex_);
  std::vector<v1::FieldRow>& rows = jobs_[job].rows;
  if (row.sample() == rows.size()) rows.push_back(row);
  return rows.size();
}

void LiveView::finish(JobId job) {
  std::lock_guard lock(mutex_);
  std::erase(finished_, job);  // a job retried and finished again is counted from its latest end
  finished_.push_back(job);
  if (finished_.size() <= kKeptFinished) return;
  if (const auto entry = jobs_.find(finished_.front()); entry != jobs_.end()) {
    entry->second.rows.clear();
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

std::vector<v1::FieldRow> LiveView::rows_from(JobId job, std::uint64_t first) const {
  std::lock_guard lock(mutex_);
  const auto entry = jobs_.find(job);
  if (entry == jobs_.end() || first >= entry->second.rows.size()) return {};
  return {entry->second.rows.begin() + static_cast<std::ptrdiff_t>(first), entry->second.rows.end()};
}

}  // namespace pipeflow::server
