// pipeflow submit SCENE [--set path=value]... [--force] [--name NAME] [--label key=value]...: queues one scene.
#include <iostream>
#include <memory>

#include "commands.h"
#include "connection.h"
#include "job_table.h"
#include "naming.h"
#include "output.h"
#include "scene/scene_file.h"

namespace pipeflow::client {

namespace {
struct SubmitOptions {
  std::string scene;
  std::vector<std::string> overrides;
  bool force = false;
  NamingOptions naming;
  OutputFormat format = OutputFormat::table;
};

void run_submit(const ClientOptions& client, const SubmitOptions& options) {
  v1::SubmitRequest request;
  v1::Scene& scene = *request.mutable_scene();
  scene = scene::read_scene_file(options.scene);
  for (const std::string& note : scene::apply_overrides(scene, options.overrides))
    std::cerr << "pipeflow: " << note << '\n';
  request.set_force(options.force);
  request.set_name(options.naming.name);
  set_labels(options.naming.labels, *request.mutable_labels());
  request.set_request_id(new_request_id());

  Connection connection(client);
  const auto response = connection.call_with_retries(&v1::Pipeflow::StubInterface::Submit, request);
  const v1::Job& job = response.job();
  if (response.reused())
    std::cerr << job.id() << ": the stored result of an identical scene is reused (--force runs it again)\n";
  if (options.format == OutputFormat::table)
    std::cout << job.id() << '\n';
  else
    print_response(std::cout, response, {{"id"}, {"state"}, {"reused"}},
                   {job.id(), state_name(job.state()), response.reused()}, options.format);
}
}  // namespace

void add_submit_command(CLI::App& app, const ClientOptions& client) {
  auto options = std::make_shared<SubmitOptions>();
  CLI::App* submit = app.add_subcommand("submit", "Queue one scene as a job; prints the job's id");
  submit->add_option("scene", options->scene, "Scene file: protobuf text format or JSON")->required();
  submit
      ->add_option("--set", options->overrides,
                   "Override a field: path=value, e.g. pipe.diameter_ratio=4 (repeatable)")
      ->allow_extra_args(false);  // one path=value per --set, so that a scene after it stays the scene
  submit->add_flag("--force", options->force, "Run it even when an identical scene has a stored result");
  add_naming_options(*submit, options->naming, "Name the job (need not be unique): A-Z a-z 0-9 . _ -",
                     "Label the job, key=value");
  add_output_option(*submit, options->format);
  submit->callback([&client, options] { run_submit(client, *options); });
}

}  // namespace pipeflow::client
