#pragma once
// The study of a sweep (GetStudy) from its stored jobs: one row per point of the non-seed axes with the
// statistics over its seeds, and the fit asked for. It knows nothing of gRPC: the handler checks the
// request, loads the jobs and answers with what this returns or throws.
#include <filesystem>
#include <span>
#include <stdexcept>

#include "job_store.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

// A stored scene or result file that no longer reads: the server's data is at fault, not the request.
class StoredDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The jobs of one sweep in point order, grouped into rows in the order their points first come; a row's
// runs are its jobs, its succeeded runs those that succeeded with a summary, and each estimate is their
// mean with its standard error s / sqrt(n) (0 for one run). The lognormal fit reads the runs' result
// files under `data_dir`: one that does not read is left out, and its row's `problem` says so. Throws
// fits::FitError when the rows do not allow request.fit(), and StoredDataError when a fit needs a stored
// scene that does not load.
v1::Study build_study(std::span<const Job> jobs, const v1::GetStudyRequest& request,
                      const std::filesystem::path& data_dir);

}  // namespace pipeflow::server
