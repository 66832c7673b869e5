#include "status_page.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/time_util.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <initializer_list>
#include <stdexcept>

#include "field_rows.h"
#include "pipeflow/v1/json_mapping.h"
#include "pipeflow_service.h"
#include "request_checks.h"
#include "rpc_status.h"
// After Eigen (through request_checks.h): httplib.h brings <resolv.h>, whose macro _res breaks Eigen's
// parameters of that name.
#include <httplib.h>

namespace pipeflow::server {

extern const char* const kStatusPageHtml;  // status_page.html, embedded by server/CMakeLists.txt

namespace {

using httplib::Request;
using httplib::Response;

// Not "application/json", which httplib compresses for a browser with brotli at its slowest quality
// (half a minute for the 3 MB of a live answer): the JSON goes as it is.
constexpr const char* kJson = "application/json; charset=utf-8";

int http_status(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return 200;
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::OUT_OF_RANGE: return 400;
    case grpc::StatusCode::UNAUTHENTICATED: return 401;
    case grpc::StatusCode::PERMISSION_DENIED: return 403;
    case grpc::StatusCode::NOT_FOUND: return 404;
    case grpc::StatusCode::FAILED_PRECONDITION: return 409;
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::UNAVAILABLE: return 503;
    default: return 500;
  }
}

// {"error": MESSAGE} with the HTTP status; a refused call's message is the gRPC status's own.
void refuse(Response& out, int status, const std::string& message) {
  google::protobuf::Struct body;
  (*body.mutable_fields())["error"].set_string_value(message);
  out.status = status;
  out.set_content(pipeflow::to_json(body), kJson);
}
void refuse(Response& out, const grpc::Status& status) {
  refuse(out, http_status(status.error_code()), status.error_message());
}

void answer(Response& out, const grpc::Status& status, const google::protobuf::Message& message) {
  if (!status.ok()) return refuse(out, status);
  out.set_content(pipeflow::to_json(message), kJson);
}

// Refuses (400) a query with a parameter not among `allowed`, or one given twice; returns whether it did.
bool refused_parameters(const Request& in, Response& out, std::initializer_list<std::string_view> allowed) {
  for (const auto& [name, value] : in.params) {
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      std::string names;
      for (std::string_view known : allowed) names += (names.empty() ? "" : ", ") + std::string(known);
      refuse(out, 400, "unknown parameter '" + name + "'" + (allowed.size() ? " (allowed: " + names + ")" : ""));
      return true;
    }
    if (in.get_param_value_count(name.c_str()) > 1) {
      refuse(out, 400, "parameter '" + name + "' is given more than once");
      return true;
    }
  }
  return false;
}

template <class Number>
bool parse_number(const Request& in, Response& out, const char* name, Number& value) {
  if (!in.has_param(name)) return true;
  const std::string text = in.get_param_value(name);
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error == std::errc() && end == text.data() + text.size()) return true;
  refuse(out, 400, std::string(name) + ": '" + text + "' is not a whole number from 0 to " +
                       std::to_string(std::numeric_limits<Number>::max()));
  return false;
}

// An enum parameter by its value's name in any case ("running", "beverloo").
template <class Enum>
bool parse_name(const Request& in, Response& out, const char* name, Enum& value) {
  if (!in.has_param(name)) return true;
  const std::string text = in.get_param_value(name);
  const auto lower = [](std::string word) {
    std::transform(word.begin(), word.end(), word.begin(), [](unsigned char c) { return std::tolower(c); });
    return word;
  };
  const google::protobuf::EnumDescriptor* names = google::protobuf::GetEnumDescriptor<Enum>();
  std::string known;
  for (int i = 0; i < names->value_count(); ++i) {
    const std::string candidate = lower(names->value(i)->name());
    if (candidate == lower(text)) {
      value = static_cast<Enum>(names->value(i)->number());
      return true;
    }
    known += (known.empty() ? "" : ", ") + candidate;
  }
  refuse(out, 400, std::string(name) + ": '" + text + "' is not one of " + known);
  return false;
}

// Whether a request's Host header (HOST, HOST:PORT, [IPV6]:PORT) names this machine's loopback literally
// or as the server's --http names it.
bool loopback_host(const std::string& header, const std::string& listen_host) {
  const std::string host = header.starts_with('[') ? header.substr(1, header.find(']') - 1)
                                                   : header.substr(0, header.find(':'));
  return is_literal_loopback(host) || host == listen_host;
}

}  // namespace

StatusPage::StatusPage(Coordinator& coordinator, const AccessControl& access, const StatusPageOptions& options)
    : coordinator_(coordinator),
      access_(access),
      service_(std::make_unique<PipeflowService>(coordinator, open_)),
      listen_host_(split_listen_address(options.listen).host) {
  if (options.tls_cert.empty()) {
    http_ = std::make_unique<httplib::Server>();
  } else {
    auto https = std::make_unique<httplib::SSLServer>(options.tls_cert.c_str(), options.tls_key.c_str());
    if (!https->is_valid())
      throw std::runtime_error("the status page cannot use " + options.tls_cert + " and " + options.tls_key);
    http_ = std::move(https);
  }
  // SO_REUSEADDR alone: httplib's default SO_REUSEPORT would let a second server share the port.
  http_->set_socket_options([](socket_t socket) {
    const int yes = 1;
    ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // A browser's idle connection holds a thread until it times out: short, so that a stop is quick.
  http_->set_keep_alive_timeout(1);
  route();
}

std::unique_ptr<StatusPage> StatusPage::start(Coordinator& coordinator, const AccessControl& access,
                                              const StatusPageOptions& options) {
  std::unique_ptr<StatusPage> page(new StatusPage(coordinator, access, options));
  const HostAndPort address = split_listen_address(options.listen);
  const std::optional<int> port = port_number(address);
  if (!port) return nullptr;
  page->port_ = *port == 0 ? page->http_->bind_to_any_port(address.host) : *port;
  if (page->port_ <= 0 || (*port != 0 && !page->http_->bind_to_port(address.host, *port))) return nullptr;
  page->url_ = (options.tls_cert.empty() ? "http://" : "https://") + with_bound_port(options.listen, page->port_);
  page->listener_ = std::thread([http = page->http_.get()] { http->listen_after_bind(); });
  // stop() only stops a server that is running: wait until it is, so that the destructor never waits forever.
  while (!page->http_->is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return page;
}

StatusPage::~StatusPage() {
  if (listener_.joinable()) {
    http_->stop();
    listener_.join();
  }
}

void StatusPage::route() {
  // Read-only: GET (and HEAD, which httplib answers from the GET handlers); the token before any data.
  http_->set_pre_routing_handler([this](const Request& in, Response& out) {
    if (in.method != "GET" && in.method != "HEAD") {
      out.set_header("Allow", "GET, HEAD");
      refuse(out, 405, in.method + " is not served: the status page is read-only (GET)");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (in.path.starts_with("/api/")) {
      if (access_.open() && !loopback_host(in.get_header_value("Host"), listen_host_)) {
        refuse(out, 403,
               "Host '" + in.get_header_value("Host") + "' is not a loopback address: without a token the page "
               "answers only requests that name it by one (against DNS rebinding); open " + url_ + "/");
        return httplib::Server::HandlerResponse::Handled;
      }
      const auto header = in.headers.find("Authorization");
      const grpc::Status access = access_.check(
          header == in.headers.end() ? std::nullopt : std::optional<std::string_view>(header->second),
          ServiceName::pipeflow);
      if (!access.ok()) {
        refuse(out, access);
        return httplib::Server::HandlerResponse::Handled;
      }
      out.set_header("Cache-Control", "no-store");
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  http_->set_error_handler([](const Request& in, Response& out) {
    if (out.status == 404 && out.body.empty()) refuse(out, 404, "no such page: " + in.path);
  });
  http_->set_exception_handler([](const Request&, Response& out, std::exception_ptr error) {
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      refuse(out, 500, e.what());
    }
  });

  http_->Get("/", [](const Request&, Response& out) {
    out.set_content(kStatusPageHtml, "text/html; charset=utf-8");
  });
  http_->Get("/api/jobs", [this](const Request& in, Response& out) {
    v1::ListJobsRequest request;
    std::uint32_t page_size = 0;
    v1::JobState state = v1::JOB_STATE_UNSPECIFIED;
    if (refused_parameters(in, out, {"sweep_id", "state", "page_size", "page_token"}) ||
        !parse_name(in, out, "state", state) || !parse_number(in, out, "page_size", page_size))
      return;
    request.set_sweep_id(in.get_param_value("sweep_id"));
    request.set_state(state);
    request.set_page_size(page_size);
    request.set_page_token(in.get_param_value("page_token"));
    grpc::ServerContext context;
    v1::ListJobsResponse response;
    answer(out, service_->ListJobs(&context, &request, &response), response);
  });
  http_->Get(R"(/api/jobs/([^/]+))", [this](const Request& in, Response& out) {
    if (refused_parameters(in, out, {})) return;
    v1::GetJobRequest request;
    request.set_job_id(in.matches[1]);
    grpc::ServerContext context;
    v1::Job response;
    answer(out, service_->GetJob(&context, &request, &response), response);
  });
  // {"job_id", "state", "finished", "more": whether rows held now were left out, "next": the sample to
  //  ask for next, "rows": [FieldRow...], "gone": [FieldRowsGone...]}: the rows from `from` on, about
  //  RowEvents::kBytes of them at a time.
  http_->Get(R"(/api/jobs/([^/]+)/live)", [this](const Request& in, Response& out) {
    std::uint64_t next = 0;
    if (refused_parameters(in, out, {"from"}) || !parse_number(in, out, "from", next)) return;
    v1::GetJobRequest request;
    request.set_job_id(in.matches[1]);
    const auto id = check_request(request);
    if (const auto* error = std::get_if<grpc::Status>(&id)) return refuse(out, *error);
    auto job = coordinator_.with_store([&](JobStore& store, Timestamp) { return store.get(std::get<JobId>(id)); });
    if (!job.ok()) return refuse(out, to_grpc(job.status(), request.job_id()));
    std::string rows, gone;  // JSON arrays' elements
    const auto append = [](std::string& list, const google::protobuf::Message& message) {
      if (!list.empty()) list += ',';
      list += pipeflow::to_json(message);
    };
    const auto take = [&](const v1::WatchEvent& event) {
      for (const v1::FieldRow& row : event.field_rows()) append(rows, row);
      if (event.has_field_rows_gone()) append(gone, event.field_rows_gone());
      return false;  // one event's worth per answer
    };
    RowEvents events(take, google::protobuf::util::TimeUtil::GetCurrentTime());
    const bool more = !send_field_rows(*job, coordinator_.live(), coordinator_.options().data_dir, next, events);
    if (!more) events.flush();
    out.set_content("{\"job_id\":\"" + to_string(job->id) + "\",\"state\":\"" + std::string(to_string(job->state)) +
                        "\",\"finished\":" + (is_finished(job->state) ? "true" : "false") +
                        ",\"more\":" + (more ? "true" : "false") +
                        ",\"next\":" + std::to_string(next) + ",\"rows\":[" + rows + "],\"gone\":[" + gone + "]}",
                    kJson);
  });
  http_->Get("/api/study", [this](const Request& in, Response& out) {
    v1::GetStudyRequest request;
    v1::StudyFit fit = v1::NO_FIT;
    if (refused_parameters(in, out, {"sweep_id", "fit"}) || !parse_name(in, out, "fit", fit))
      return;
    request.set_sweep_id(in.get_param_value("sweep_id"));
    request.set_fit(fit);
    grpc::ServerContext context;
    v1::Study response;
    answer(out, service_->GetStudy(&context, &request, &response), response);
  });
}

}  // namespace pipeflow::server
