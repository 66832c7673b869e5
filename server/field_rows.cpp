#include "field_rows.h"

#include <algorithm>
#include <limits>

#include "runfile/h5md_format.h"
#include "runfile/run_file.h"

namespace pipeflow::server {

RowEvents::RowEvents(Write write, const google::protobuf::Timestamp& time) : write_(std::move(write)) {
  *event_.mutable_time() = time;
}

bool RowEvents::add(v1::FieldRow row) {
  if (bytes_ + row.ByteSizeLong() > kBytes && !flush()) return false;
  bytes_ += row.ByteSizeLong();
  *event_.add_field_rows() = std::move(row);
  return true;
}

bool RowEvents::gone(std::uint64_t first, std::uint64_t count, const std::string& reason) {
  if (event_.field_rows_size() > 0 && !flush()) return false;
  v1::FieldRowsGone& gone = *event_.mutable_field_rows_gone();
  gone.set_first(first);
  gone.set_count(count);
  gone.set_reason(reason);
  return true;
}

bool RowEvents::flush() {
  if (event_.field_rows_size() == 0 && !event_.has_field_rows_gone()) return true;
  wrote_ = true;
  const bool open = write_(event_);
  event_.clear_field_rows();
  event_.clear_field_rows_gone();
  bytes_ = 0;
  return open;
}

namespace {

// The rows of a run file's t x z fields from sample `first` on, as many as make about `bytes`.
std::vector<v1::FieldRow> read_file_rows(const runfile::RunFile& run, std::uint64_t first, std::size_t bytes) {
  const runfile::TimeSeries phi = runfile::observable(runfile::kPackingFraction);
  const runfile::TimeSeries mdot = runfile::observable(runfile::kSlabMassFlux);
  const std::uint64_t slabs = run.shape(phi.value()).at(1);
  const std::uint64_t count = std::max<std::uint64_t>(1, bytes / (16 * slabs + 16));
  const auto packing_fraction = run.read_rows(phi.value(), first, count);
  const auto slab_mass_flux = run.read_rows(mdot.value(), first, count);
  const auto times = run.read_rows(phi.time(), first, count);
  std::vector<v1::FieldRow> rows(times.values.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].set_sample(first + i);
    rows[i].set_time(times.values[i]);
    const auto row_of = [&](const runfile::RunFile::Array& field) { return field.values.begin() + i * slabs; };
    rows[i].mutable_packing_fraction()->Add(row_of(packing_fraction), row_of(packing_fraction) + slabs);
    rows[i].mutable_slab_mass_flux()->Add(row_of(slab_mass_flux), row_of(slab_mass_flux) + slabs);
  }
  return rows;
}

// Sends a finished job's rows from sample `next` on from its result file, which holds every row.
bool send_file_rows(const Job& job, const std::filesystem::path& file, std::uint64_t& next, RowEvents& out) {
  try {
    const runfile::RunFile run(file);
    const std::uint64_t total = run.shape(runfile::observable(runfile::kPackingFraction).value()).at(0);
    while (next < total) {
      for (v1::FieldRow& row : read_file_rows(run, next, RowEvents::kBytes)) {
        if (!out.add(std::move(row))) return false;
        ++next;
      }
    }
    return true;
  } catch (const std::exception& e) {
    const std::uint64_t first = next;
    next = std::numeric_limits<std::uint64_t>::max();  // none to come
    return out.gone(first, next - first, "the result file of " + to_string(job.id) + " cannot be read: " + e.what());
  }
}

}  // namespace

bool send_field_rows(const Job& job, const LiveView& live, const std::filesystem::path& data_dir,
                     std::uint64_t& next, RowEvents& out) {
  if (is_finished(job.state) && job.result_path) return send_file_rows(job, data_dir / *job.result_path, next, out);
  LiveView::HeldRows held = live.rows_from(job.id, next);
  if (held.first > next) {
    const LiveRowLimits& limits = live.limits();
    const std::string reason =
        is_finished(job.state)
            ? "job " + to_string(job.id) + " is " + std::string(to_string(job.state)) + " and has no result file"
            : "the server holds the latest " + std::to_string(limits.bytes_per_job >> 20) +
                  " MiB of a running job's rows (" + std::to_string(limits.bytes_total >> 20) +
                  " MiB over all jobs: pipeflow-server --live-rows-per-job, --live-rows-total); the job's "
                  "result file will hold every row";
    if (!out.gone(next, held.first - next, reason)) return false;
    next = held.first;
  }
  for (v1::FieldRow& row : held.rows) {
    if (!out.add(std::move(row))) return false;
    ++next;
  }
  return true;
}

}  // namespace pipeflow::server
