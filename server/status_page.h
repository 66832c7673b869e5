#pragma once
// pipeflow-server --http: a read-only status page (server/status_page.html, built into the program) and
// the JSON it draws, served over HTTP from threads of its own:
//   GET /                          the page
//   GET /api/jobs?sweep=&state=&page_size=&page_token=   ListJobs
//   GET /api/jobs/ID               GetJob
//   GET /api/jobs/ID/live?from=N   the job's t x z field rows from sample N on, as Watch sends them
//   GET /api/study?sweep=&fit=     GetStudy
// The answers are the gRPC calls' own, as JSON: the same handlers make them. Other methods get 405, other
// paths 404, a bad parameter 400; with a token configured, /api/ needs "Authorization: Bearer TOKEN" as
// the gRPC calls do, and with TLS configured the page is served over HTTPS with the same certificate.
#include <memory>
#include <string>
#include <thread>

#include "access.h"
#include "coordinator.h"

namespace httplib {
class Server;
}

namespace pipeflow::server {

struct StatusPageOptions {
  std::string listen;             // HOST:PORT or [IPV6]:PORT; port 0 picks a free one
  std::string tls_cert, tls_key;  // both set: HTTPS
};

class PipeflowService;

class StatusPage {
 public:
  // Serves at options.listen until destroyed. Empty when the address has no port number or cannot be
  // bound (bind_error says why); throws std::runtime_error when the TLS files do not load.
  static std::unique_ptr<StatusPage> start(Coordinator& coordinator, const AccessControl& access,
                                           const StatusPageOptions& options);
  // Stops taking requests and waits for those being served.
  ~StatusPage();
  StatusPage(const StatusPage&) = delete;
  StatusPage& operator=(const StatusPage&) = delete;

  // http://HOST:PORT or https://HOST:PORT, with the port bound.
  const std::string& url() const { return url_; }

 private:
  StatusPage(Coordinator& coordinator, const AccessControl& access, const StatusPageOptions& options);
  void route();

  Coordinator& coordinator_;
  const AccessControl& access_;
  AccessControl open_;  // the handlers' own check: the page checks the token before it calls them
  std::unique_ptr<PipeflowService> service_;
  std::unique_ptr<httplib::Server> http_;
  const std::string listen_host_;  // as --http names it
  int port_ = 0;
  std::string url_;
  std::thread listener_;
};

}  // namespace pipeflow::server
