#pragma once
// Every gRPC status the server answers with, made here only: with the google.rpc error details that
// service.proto's header lists for its code, or the message alone (INTERNAL, UNAUTHENTICATED, ...).
#include <grpcpp/support/status.h>

#include <string>
#include <variant>
#include <vector>

#include "job_store.h"
#include "scene/scene_error.h"
#include "status.h"

namespace pipeflow::server {

// INVALID_ARGUMENT with one BadRequest violation per problem; `prefix` is prepended to each field path
// ("scene." for a Submit). Every status made here fits gRPC's metadata limit (service.proto's header):
// past the first problems (at most 20, within 2 KiB) the rest are counted in one more violation, and
// the message is cut at 1 KiB.
grpc::Status invalid_argument(const std::vector<scene::SceneProblem>& problems, const std::string& prefix = "");
grpc::Status invalid_argument(const std::string& field, const std::string& description);
grpc::Status not_found(const std::string& resource_type, const std::string& name, const std::string& message);
grpc::Status failed_precondition(const std::string& type, const std::string& subject, const std::string& message);
grpc::Status resource_exhausted(const std::string& subject, const std::string& message);
// INTERNAL with an id ("internal error E1a2b3c4d"); the message, which may name SQL and paths, goes to the
// server's log under that id only.
grpc::Status internal_error(const std::string& message);
// The access check's refusals: the message alone, which says what token is missing or wrong.
grpc::Status unauthenticated(const std::string& message);
grpc::Status permission_denied(const std::string& message);

// OK, or INVALID_ARGUMENT naming the field when its `bytes` are over `limit` (pipeflow/v1/limits.h).
grpc::Status size_limit(const std::string& field, std::size_t bytes, std::size_t limit);
// A value from a request for an error message: quoted when short, else its length only.
std::string quoted_value(const std::string& text);

// The id in a request field, or INVALID_ARGUMENT naming the field (echoing it only when short).
std::variant<JobId, grpc::Status> job_id_field(const std::string& text, const std::string& field);
std::variant<SweepId, grpc::Status> sweep_id_field(const std::string& text, const std::string& field);
// A job or a sweep, for the calls that take either.
std::variant<std::variant<JobId, SweepId>, grpc::Status> job_or_sweep_id_field(const std::string& text,
                                                                               const std::string& field);

// A store's Status as the gRPC status the service answers with: NOT_FOUND, FAILED_PRECONDITION and
// ABORTED get their detail, naming `subject` (the id asked for).
grpc::Status to_grpc(const Status& status, const std::string& subject);

}  // namespace pipeflow::server
