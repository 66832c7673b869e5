#pragma once
// The channel to pipeflow-server and the calls on it: TLS when --tls-ca is given, the token of
// --token-file on every call, the --timeout deadline on unary calls.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <iterator>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "client_options.h"
#include "errors.h"
#include "pipeflow/v1/service.grpc.pb.h"

namespace pipeflow::client {

// A new request id for a submission: 128 random bits in hex.
std::string new_request_id();

// Whether a call failed for want of an answer (the server could not be reached, or did not answer in
// time), which trying again may mend, rather than by the server's refusal.
inline bool unanswered(const grpc::Status& status) {
  return status.error_code() == grpc::StatusCode::UNAVAILABLE ||
         status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED;
}

class Connection {
 public:
  // Reads the CA and token files; throws ClientError (bad input) when one cannot be read or is empty, or
  // the token file is open to others than its owner.
  explicit Connection(const ClientOptions& options);

  // One try of a unary call with the token, answering by `deadline`: its status, and its response in
  // `response`.
  template <class Request, class Response>
  grpc::Status try_call(grpc::Status (v1::Pipeflow::StubInterface::*method)(grpc::ClientContext*, const Request&,
                                                                            Response*),
                        const Request& request, Response& response, std::chrono::system_clock::time_point deadline) {
    grpc::ClientContext context;
    authorize(context);
    context.set_deadline(deadline);
    return (stub_.get()->*method)(&context, request, &response);
  }

  // A unary call, e.g. call(&v1::Pipeflow::StubInterface::GetJob, request), with the token and the
  // unary deadline. Throws RpcError unless it succeeds.
  template <class Request, class Response>
  Response call(grpc::Status (v1::Pipeflow::StubInterface::*method)(grpc::ClientContext*, const Request&,
                                                                    Response*),
                const Request& request) {
    Response response;
    throw_if_error(try_call(method, request, response, std::chrono::system_clock::now() + timeout_));
    return response;
  }

  // Every item of a paged listing (ListJobs, ListSweeps), e.g. call_all_pages(&...::ListJobs, request,
  // &v1::ListJobsResponse::mutable_jobs): the calls follow next_page_token until the server gives none.
  template <class Request, class Response, class Item>
  std::vector<Item> call_all_pages(grpc::Status (v1::Pipeflow::StubInterface::*method)(grpc::ClientContext*,
                                                                                    const Request&, Response*),
                                   Request request, google::protobuf::RepeatedPtrField<Item>* (Response::*items)()) {
    std::vector<Item> all;
    do {
      Response page = call(method, request);
      std::move((page.*items)()->begin(), (page.*items)()->end(), std::back_inserter(all));
      request.set_page_token(page.next_page_token());
    } while (!request.page_token().empty());
    return all;
  }

  // A call whose request carries a request id, so that the server answers a repeat with what the first
  // made (Submit, SubmitSweep): tried again, twice, after 1 and 2 s, when the server could not be
  // reached or did not answer in time, since the first may have arrived.
  template <class Request, class Response>
  Response call_with_retries(grpc::Status (v1::Pipeflow::StubInterface::*method)(grpc::ClientContext*,
                                                                                 const Request&, Response*),
                             const Request& request) {
    for (int attempt = 1;; ++attempt) {
      Response response;
      const grpc::Status status = try_call(method, request, response, std::chrono::system_clock::now() + timeout_);
      if (!unanswered(status) || attempt == 3) {
        throw_if_error(status);
        return response;
      }
      std::this_thread::sleep_for(std::chrono::seconds(attempt));
    }
  }

  // For streaming calls, which set their own deadline: adds the token to the call's metadata.
  void authorize(grpc::ClientContext& context) const;
  v1::Pipeflow::StubInterface& stub() { return *stub_; }
  std::chrono::system_clock::duration timeout() const { return timeout_; }

 private:
  std::unique_ptr<v1::Pipeflow::StubInterface> stub_;
  std::string authorization_;  // "Bearer TOKEN"; empty without a token file
  std::chrono::system_clock::duration timeout_;
};

}  // namespace pipeflow::client
