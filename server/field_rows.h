#pragma once
// A job's t x z field rows from a given sample on, as Watch sends them and the HTTP status page serves
// them: a finished job's from its result file, a running one's from the live view, with the rows
// neither holds announced as gone.
#include <cstdint>
#include <filesystem>
#include <functional>

#include "job_store.h"
#include "live_view.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

// Field rows gathered into events of about kBytes, below gRPC's default message limit of 4 MiB, each
// handed to `write`; every call returns false once `write` did (the caller went away, or wants no more).
class RowEvents {
 public:
  static constexpr std::size_t kBytes = 1 << 20;
  using Write = std::function<bool(const v1::WatchEvent&)>;
  RowEvents(Write write, const google::protobuf::Timestamp& time);
  bool add(v1::FieldRow row);
  // Rows first, ..., first + count - 1 are skipped: the rows added next come after them.
  bool gone(std::uint64_t first, std::uint64_t count, const std::string& reason);
  bool flush();
  bool wrote() const { return wrote_; }

 private:
  Write write_;
  v1::WatchEvent event_;
  std::size_t bytes_ = 0;
  bool wrote_ = false;
};

// Sends a job's rows from sample `next` on and advances `next` past each row (or gone range) handed to
// `out`: a finished job's from its result file; else those the live view holds, after a FieldRowsGone
// for any before them that it holds no longer. Returns false when `out` stopped taking them.
bool send_field_rows(const Job& job, const LiveView& live, const std::filesystem::path& data_dir,
                     std::uint64_t& next, RowEvents& out);

}  // namespace pipeflow::server
