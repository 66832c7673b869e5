// The pipeflow command as a user drives it, against real pipeflow-server and pipeflow-worker processes
// on loopback: a session from a sweep to a downloaded file, the exit codes of bad input (client/README.md
// "Errors and exit codes"), tokens and TLS.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/message_differencer.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <regex>

#include "pipeflow/v1/tradeoff.pb.h"
#include "service_harness.h"
#include "support/test_support.h"

namespace pipeflow::testing {
namespace {

using testing::kTinyFlowScene;
using testing::ScratchDir;

std::string trimmed(const std::string& text) {
  const auto first = text.find_first_not_of(" \n");
  return first == std::string::npos ? "" : text.substr(first, text.find_last_not_of(" \n") - first + 1);
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return at == std::string::npos ? text : text.replace(at, from.size(), to);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts{""};
  for (char c : text) {
    if (c == separator)
      parts.emplace_back();
    else
      parts.back().push_back(c);
  }
  return parts;
}

// `pipeflow jobs -o json`: an array of Job messages in protobuf's JSON mapping.
std::vector<v1::Job> parse_jobs_json(const std::string& json) {
  v1::ListJobsResponse response;
  const auto status = google::protobuf::util::JsonStringToMessage("{\"jobs\": " + json + "}", &response);
  EXPECT_TRUE(status.ok()) << status.ToString() << '\n' << json;
  return {response.jobs().begin(), response.jobs().end()};
}

// The fields of one CSV line (RFC 4180: a quoted field may hold commas and doubled quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      fields.back() += '"';
      ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

// CSV output as one column -> value map per row; for output whose fields hold no line breaks.
std::vector<std::map<std::string, std::string>> csv_rows(const std::string& csv) {
  std::vector<std::string> lines = split(csv, '\n');
  if (lines.back().empty()) lines.pop_back();
  const std::vector<std::string> header = csv_fields(lines.at(0));
  std::vector<std::map<std::string, std::string>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> fields = csv_fields(lines[i]);
    EXPECT_EQ(fields.size(), header.size()) << lines[i];
    auto& row = rows.emplace_back();
    for (std::size_t column = 0; column < std::min(fields.size(), header.size()); ++column)
      row[header[column]] = fields[column];
  }
  return rows;
}

google::protobuf::Struct parsed_object(const std::string& json) {
  google::protobuf::Struct object;
  const auto status = google::protobuf::util::JsonStringToMessage(json, &object);
  EXPECT_TRUE(status.ok()) << status.ToString() << '\n' << json;
  return object;
}

// Each key of a JSON object with the JSON type of its value ("steps": string, "jammed": bool, ...), nested
// objects' keys as "summary.steps".
std::map<std::string, google::protobuf::Value::KindCase> shape(const google::protobuf::Struct& object,
                                                               const std::string& prefix = "") {
  std::map<std::string, google::protobuf::Value::KindCase> keys;
  for (const auto& [key, value] : object.fields()) {
    keys[prefix + key] = value.kind_case();
    if (value.has_struct_value()) keys.merge(shape(value.struct_value(), prefix + key + "."));
  }
  return keys;
}

// The HDF5 file the server stores for a job (results/JOB-ATTEMPT.h5).
std::filesystem::path stored_result(const std::filesystem::path& data_dir, const std::string& job) {
  for (const auto& entry : std::filesystem::directory_iterator(data_dir / "results")) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(job + "-") && name.ends_with(".h5")) return entry.path();
  }
  ADD_FAILURE() << "no stored result for " << job;
  return {};
}

// The process of each local worker (by number) as the server's log last named it.
std::map<int, pid_t> local_worker_processes(const std::string& server_log) {
  static const std::regex started(R"(local worker (\d+) is process (\d+))");
  std::map<int, pid_t> processes;
  for (auto match = std::sregex_iterator(server_log.begin(), server_log.end(), started);
       match != std::sregex_iterator(); ++match)
    processes[std::stoi((*match)[1])] = std::stoi((*match)[2]);
  return processes;
}

// Whether a process exists and is not a zombie (an orphan's zombie may never be reaped in a container).
bool process_running(pid_t pid) {
  const std::string stat = read_text("/proc/" + std::to_string(pid) + "/stat");  // "PID (NAME) STATE ..."
  const auto name_end = stat.rfind(')');
  return name_end != std::string::npos && name_end + 2 < stat.size() && stat[name_end + 2] != 'Z';
}

// Kills the server (SIGKILL) and expects its local workers to exit with it, as pipeflow-worker serve
// --parent promises; any still running are then killed, so that none outlives the test.
void kill_server_and_expect_its_local_workers_to_exit(Server& server) {
  const std::map<int, pid_t> workers = local_worker_processes(server.log());
  EXPECT_FALSE(workers.empty()) << server.log();
  server.stop(SIGKILL);
  const auto running = [](const auto& worker) { return process_running(worker.second); };
  wait_until([&] { return std::none_of(workers.begin(), workers.end(), running); }, std::chrono::seconds(20));
  for (const auto& [number, pid] : workers) {
    if (!process_running(pid)) continue;
    ADD_FAILURE() << "local worker " << number << " (process " << pid << ") outlived the killed server";
    ::kill(pid, SIGKILL);
  }
}

// The full path of a program found on PATH, or "" when there is none.
std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  for (const std::string& directory : split(path ? path : "", ':')) {
    const std::filesystem::path candidate = std::filesystem::path(directory) / program;
    if (!directory.empty() && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

// Two diameter ratios times three seeds: six jobs of a tiny flow.
std::string tiny_sweep() {
  return "base {\n" + std::string(kTinyFlowScene) +
         "}\n"
         "axes { path: \"pipe.diameter_ratio\" values: [4, 5] }\n"
         "axes { path: \"seed\" range { first: 1 count: 3 } }\n";
}

TEST(ServiceCli, SessionWithLocalWorkersFromSweepToDownloadedFile) {
  ScratchDir dir;
  Server server(dir / "data", {"--local-workers", "2"});
  Cli pipeflow(dir, server.address());

  const CommandResult submitted = pipeflow({"sweep", dir.write("tiny.sweep", tiny_sweep()).string()});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string sweep = trimmed(submitted.out);
  EXPECT_TRUE(std::regex_match(sweep, std::regex("s[0-9]+"))) << submitted.out;
  EXPECT_TRUE(contains(submitted.err, "6 jobs, 0 reused")) << submitted.err;

  const CommandResult watched = pipeflow({"watch", sweep});
  ASSERT_EQ(watched.exit_code, 0) << watched.err << server.log();

  const CommandResult listed = pipeflow({"jobs", "--sweep", sweep, "-o", "json"});
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  const std::vector<v1::Job> jobs = parse_jobs_json(listed.out);
  ASSERT_EQ(jobs.size(), 6u) << listed.out;
  for (const v1::Job& job : jobs) {
    EXPECT_EQ(job.state(), v1::SUCCEEDED) << job.id() << ": " << job.failure().message();
    EXPECT_EQ(job.sweep_id(), sweep);
  }

  const CommandResult study = pipeflow({"study", sweep, "-o", "csv"});
  ASSERT_EQ(study.exit_code, 0) << study.err;
  const auto rows = csv_rows(study.out);
  ASSERT_EQ(rows.size(), 2u) << study.out;
  const std::vector<std::string> ratios{"4", "5"};
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].at("pipe.diameter_ratio"), ratios[i]) << study.out;
    EXPECT_EQ(rows[i].at("runs"), "3") << study.out;
    EXPECT_EQ(rows[i].at("succeeded"), "3") << study.out;
  }

  // A law per row, read from the runs' files; Beverloo needs more rows than its two parameters.
  const CommandResult lognormal = pipeflow({"study", sweep, "--fit", "lognormal", "-o", "csv"});
  ASSERT_EQ(lognormal.exit_code, 0) << lognormal.err;
  const auto fitted = csv_rows(lognormal.out);
  ASSERT_FALSE(fitted.empty()) << lognormal.out;
  EXPECT_EQ(fitted[0].at("parameter"), "Q0 [pipe.diameter_ratio=4]") << lognormal.out;
  EXPECT_GT(std::stod(fitted[0].at("value_mean")), 0) << lognormal.out;
  const CommandResult beverloo = pipeflow({"study", sweep, "--fit", "beverloo"});
  EXPECT_EQ(beverloo.exit_code, 4) << beverloo.out;
  EXPECT_NE(beverloo.err.find("needs more than 2 points"), std::string::npos) << beverloo.err;
  // The lognormal's figure: one histogram and curve per row, as PNG and SVG, named on stdout.
  const std::string stem = (dir / "study").string();
  const CommandResult plotted = pipeflow({"plot", sweep, "--fit", "lognormal", "-o", stem});
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;
  EXPECT_EQ(plotted.out, stem + "-lognormal.png\n" + stem + "-lognormal.svg\n" + stem + "-lognormal.pdf\n" + stem +
                             "-lognormal.csv\n");
  EXPECT_EQ(read_text(stem + "-lognormal.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_TRUE(contains(read_text(stem + "-lognormal.svg"), "<svg"));
  EXPECT_EQ(pipeflow({"plot", sweep, "--fit", "beverloo", "-o", stem}).exit_code, 4);
  EXPECT_EQ(pipeflow({"plot", sweep, "--fit", "textures", "-o", stem}).exit_code, 2);  // a table, no figure
  // The textures table says what it compares against, and that these rows are not of its conditions.
  const CommandResult textures = pipeflow({"study", sweep, "--fit", "textures"});
  ASSERT_EQ(textures.exit_code, 0) << textures.err;
  EXPECT_TRUE(contains(textures.out, "\nfit: the paper's Fig. 13 values, of Df 2.5, Vf 0.15, lambda 23 mm"))
      << textures.out;
  EXPECT_TRUE(contains(textures.out, "\nnote: smooth, pipe.diameter_ratio=5: Df 5, not Fig. 13's conditions"))
      << textures.out;
  const std::string fit_table = textures.out.substr(textures.out.find("\nfit: "));
  for (const std::string& line : split(fit_table, '\n'))
    EXPECT_LE(std::count_if(line.begin(), line.end(), [](char c) { return (c & 0xC0) != 0x80; }), 100) << line;

  // Point 0 (pipe.diameter_ratio=4, seed=1) in full, and its file.
  const auto first_point =
      std::find_if(jobs.begin(), jobs.end(), [](const v1::Job& job) { return job.sweep_point() == 0; });
  ASSERT_NE(first_point, jobs.end());
  const std::string job = first_point->id();

  // One JSON shape for a job and its summary: `jobs` and `show` give the same keys with the same types
  // (`show` adds the scenes, which lists leave out), and pipeflow-worker run --json of the same scene a
  // summary of the same shape.
  google::protobuf::ListValue listed_objects;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(listed.out, &listed_objects).ok()) << listed.out;
  google::protobuf::Struct listed_job;
  for (const auto& value : listed_objects.values())
    if (value.struct_value().fields().at("id").string_value() == job) listed_job = value.struct_value();
  const CommandResult shown_json = pipeflow({"show", job, "-o", "json"});
  ASSERT_EQ(shown_json.exit_code, 0) << shown_json.err;
  google::protobuf::Struct shown_job = parsed_object(shown_json.out);
  EXPECT_TRUE(shown_job.fields().contains("scene") && shown_job.fields().contains("resolved_scene"));
  std::map<std::string, google::protobuf::Value::KindCase> shown_shape;
  for (const auto& [key, kind] : shape(shown_job)) {
    const std::string top = key.substr(0, key.find('.'));
    if (top != "scene" && top != "resolved_scene") shown_shape[key] = kind;
  }
  EXPECT_EQ(shape(listed_job), shown_shape) << listed_job.DebugString() << shown_json.out;
  const auto& summary = shown_job.fields().at("summary").struct_value();
  EXPECT_EQ(summary.fields().at("particles").string_value(), "30") << "a uint64: a string in the mapping";
  EXPECT_TRUE(summary.fields().at("jammed").has_bool_value());
  EXPECT_FALSE(summary.fields().contains("jam_time")) << "unset: left out";
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(
      summary, listed_job.fields().at("summary").struct_value()));
  const std::string point_scene = dir.write("point.scene", kTinyFlowScene).string();
  const CommandResult standalone = run_command({PIPEFLOW_WORKER, "run", point_scene, "--set", "pipe.diameter_ratio=4",
                                                "--set", "seed=1", "--out", (dir / "point.h5").string(), "--json"},
                                               dir / "worker-run");
  ASSERT_EQ(standalone.exit_code, 0) << standalone.err;
  EXPECT_EQ(shape(parsed_object(standalone.out)), shape(summary)) << standalone.out;

  const CommandResult shown = pipeflow({"show", job});
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  // The scene hash as the JSON has it, in decimal.
  EXPECT_TRUE(contains(shown.out, "scene hash: " + shown_job.fields().at("scene_hash").string_value() + "\n"))
      << shown.out;
  EXPECT_TRUE(contains(shown.out, "id: " + job + "\n")) << shown.out;
  EXPECT_TRUE(contains(shown.out, "state: succeeded\n")) << shown.out;
  // The summary's rows as pipeflow-worker run prints them, the derived values included.
  EXPECT_TRUE(contains(shown.out, "summary:\n  particles                   30\n")) << shown.out;
  EXPECT_TRUE(contains(shown.out, "\n  neighbour list rebuilds     ")) << shown.out;
  EXPECT_TRUE(contains(shown.out, "\n    particle_particle.a_n = 7.3124e-06 s\n")) << shown.out;

  const std::filesystem::path downloaded = dir / "out.h5";
  const CommandResult got = pipeflow({"get", job, "-o", downloaded.string()});
  ASSERT_EQ(got.exit_code, 0) << got.err;
  const std::string stored = read_text(stored_result(server.data_dir(), job));
  EXPECT_FALSE(stored.empty());
  EXPECT_TRUE(read_text(downloaded) == stored) << "the downloaded file is the stored one";
  EXPECT_TRUE(contains(got.err, std::to_string(stored.size()) + " bytes")) << got.err;
  EXPECT_FALSE(std::filesystem::exists(downloaded.string() + ".partial"));
  // With its XDMF for ParaView beside it, naming it by the name it was downloaded as.
  EXPECT_TRUE(contains(read_text(dir / "out.xdmf2"), ">out.h5:/particles/grains/position/value<"));
  EXPECT_TRUE(contains(got.err, "for ParaView: " + (dir / "out.xdmf2").string())) << got.err;

  // The same scene submitted alone is that job, unless forced.
  const std::string scene = dir.write("tiny.scene", kTinyFlowScene).string();
  const std::vector<std::string> first_point_scene{"submit", scene, "--set", "pipe.diameter_ratio=4", "--set",
                                                   "seed=1"};
  std::vector<std::string> first_point_json = first_point_scene;
  first_point_json.insert(first_point_json.end(), {"-o", "json"});
  const CommandResult reused = pipeflow(first_point_json);
  ASSERT_EQ(reused.exit_code, 0) << reused.err;
  v1::SubmitResponse reused_response;  // -o json: the response, in the mapping
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(reused.out, &reused_response).ok()) << reused.out;
  EXPECT_EQ(reused_response.job().id(), job);
  EXPECT_TRUE(reused_response.reused());
  EXPECT_TRUE(contains(reused.err, "reused")) << reused.err;
  std::vector<std::string> forced_submit = first_point_scene;
  forced_submit.push_back("--force");
  const CommandResult forced = pipeflow(forced_submit);
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  const std::string forced_job = trimmed(forced.out);
  EXPECT_TRUE(std::regex_match(forced_job, std::regex("j[0-9]+"))) << forced.out;
  for (const v1::Job& sweep_job : jobs) EXPECT_NE(forced_job, sweep_job.id()) << "a new job";
  EXPECT_EQ(pipeflow({"watch", forced_job}).exit_code, 0);

  // A killed local worker is started again, and jobs still run.
  const std::map<int, pid_t> before = local_worker_processes(server.log());
  ASSERT_EQ(before.size(), 2u) << server.log();
  ASSERT_EQ(::kill(before.at(1), SIGKILL), 0);
  EXPECT_TRUE(wait_until([&] { return local_worker_processes(server.log()).at(1) != before.at(1); },
                         std::chrono::seconds(30)))
      << server.log();
  const CommandResult after_kill = pipeflow({"submit", scene, "--set", "seed=7"});
  ASSERT_EQ(after_kill.exit_code, 0) << after_kill.err;
  const CommandResult watched_after_kill = pipeflow({"watch", trimmed(after_kill.out)});
  EXPECT_EQ(watched_after_kill.exit_code, 0) << watched_after_kill.err << server.log();

  // A result file that no longer reads leaves its run out of the fit, and its row says so; the study
  // still comes.
  std::ofstream(stored_result(server.data_dir(), job), std::ios::trunc) << "not HDF5";
  const CommandResult damaged = pipeflow({"study", sweep, "--fit", "lognormal", "-o", "csv"});
  EXPECT_EQ(damaged.exit_code, 0) << damaged.err;
  EXPECT_TRUE(contains(damaged.err, sweep + " row 1: 1 of its result files do not read (results/" + job + "-"))
      << damaged.err;
  EXPECT_FALSE(contains(damaged.err, "row 2")) << damaged.err;

  kill_server_and_expect_its_local_workers_to_exit(server);
}

TEST(ServiceCli, BadFilesAndUnknownIdsGiveTheirExitCodes) {
  ScratchDir dir;
  Server server(dir / "data");
  Cli pipeflow(dir, server.address());

  const std::string bad_scene =
      dir.write("bad.scene", replaced(kTinyFlowScene, "diameter_ratio: 4", "diameter_ratio: -1")).string();
  const CommandResult invalid = pipeflow({"submit", bad_scene});
  EXPECT_EQ(invalid.exit_code, 2) << invalid.err;
  EXPECT_TRUE(contains(invalid.err, "pipe.diameter_ratio")) << invalid.err;

  const std::string missing_scene = (dir / "missing.scene").string();
  const CommandResult missing = pipeflow({"submit", missing_scene});
  EXPECT_EQ(missing.exit_code, 2) << missing.err;
  EXPECT_TRUE(contains(missing.err, "missing.scene")) << missing.err;

  const CommandResult unknown = pipeflow({"show", "j999"});
  EXPECT_EQ(unknown.exit_code, 3) << unknown.err;
  EXPECT_TRUE(contains(unknown.err, "NOT_FOUND")) << unknown.err;
  EXPECT_TRUE(contains(unknown.err, "j999")) << unknown.err;
  // Said once: the message, not again as its detail.
  EXPECT_EQ(unknown.err.find("no job j999"), unknown.err.rfind("no job j999")) << unknown.err;
}

TEST(ServiceCli, ASweepWithOneBadBaseValueIsRefusedWithItsFirstProblemsAndACount) {
  ScratchDir dir;
  Server server(dir / "data");
  Cli pipeflow(dir, server.address());
  // Every one of the 30 points has the problem: 30 violations, more than gRPC's metadata carries whole.
  const std::string sweep = "base {\n" + replaced(kTinyFlowScene, "fill_fraction: 0.15", "fill_fraction: 0.9") +
                            "}\naxes { path: \"seed\" range { first: 1 count: 30 } }\n";
  const CommandResult refused = pipeflow({"sweep", dir.write("bad.sweep", sweep).string()});
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_FALSE(contains(refused.err, "metadata")) << refused.err;
  EXPECT_TRUE(contains(refused.err, "point 0 (seed=1): particles.fill_fraction")) << refused.err;
  EXPECT_TRUE(std::regex_search(refused.err, std::regex("and [0-9]+ more problems"))) << refused.err;
}

TEST(ServiceCli, RetryingOrCancellingAFinishedJobExitsWith4) {
  ScratchDir dir;
  Server server(dir / "data");
  auto worker = start_worker(server.address(), dir / "worker.log");
  Cli pipeflow(dir, server.address());
  const CommandResult submitted = pipeflow({"submit", dir.write("tiny.scene", kTinyFlowScene).string()});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = trimmed(submitted.out);
  ASSERT_EQ(pipeflow({"watch", job}).exit_code, 0) << read_text(dir / "worker.log");

  for (const char* command : {"retry", "cancel"}) {
    const CommandResult refused = pipeflow({command, job});
    EXPECT_EQ(refused.exit_code, 4) << command << ": " << refused.err;
    EXPECT_TRUE(contains(refused.err, "FAILED_PRECONDITION")) << command << ": " << refused.err;
  }
}

// `pipeflow sweeps -o json`: an array of SweepSummary messages in protobuf's JSON mapping.
std::vector<v1::SweepSummary> parse_sweeps_json(const std::string& json) {
  v1::ListSweepsResponse response;
  const auto status = google::protobuf::util::JsonStringToMessage("{\"sweeps\": " + json + "}", &response);
  EXPECT_TRUE(status.ok()) << status.ToString() << '\n' << json;
  return {response.sweeps().begin(), response.sweeps().end()};
}

// The files of the server's results/ and checkpoints/.
std::vector<std::string> stored_files(const std::filesystem::path& data_dir) {
  std::vector<std::string> files;
  for (const char* dir : {"results", "checkpoints"})
    for (const auto& entry : std::filesystem::directory_iterator(data_dir / dir))
      files.push_back(std::string(dir) + "/" + entry.path().filename().string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ServiceCli, NamedAndLabelledJobsAndSweepsAreListedFilteredAndDeletedWithTheirFiles) {
  ScratchDir dir;
  Server server(dir / "data", {"--local-workers", "1"});
  Cli pipeflow(dir, server.address());
  const std::string scene = dir.write("tiny.scene", kTinyFlowScene).string();
  const std::string two_seeds = "}\naxes { path: \"seed\" range { first: 11 count: 2 } }\n";
  const std::string sweep_file = dir.write("tiny.sweep", "base {\n" + std::string(kTinyFlowScene) + two_seeds).string();

  const CommandResult submitted =
      pipeflow({"submit", scene, "--name", "smoke", "--label", "owner=ana", "--label", "note=first try"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string job = trimmed(submitted.out);
  const CommandResult swept =
      pipeflow({"sweep", sweep_file, "--name", "tiny-study", "--label", "owner=ana", "--label", "campaign=seeds"});
  ASSERT_EQ(swept.exit_code, 0) << swept.err;
  const std::string sweep = trimmed(swept.out);
  ASSERT_EQ(pipeflow({"watch", job}).exit_code, 0) << server.log();
  ASSERT_EQ(pipeflow({"watch", "tiny-study"}).exit_code, 0) << "a sweep by its name\n" << server.log();

  // Names and labels are shown and filter: a sweep's jobs carry its labels.
  const CommandResult shown = pipeflow({"show", job});
  EXPECT_TRUE(contains(shown.out, "name: smoke\n")) << shown.out;
  EXPECT_TRUE(contains(shown.out, "labels: note=first try, owner=ana\n")) << shown.out;
  const auto by_name = parse_jobs_json(pipeflow({"jobs", "--name", "smoke", "-o", "json"}).out);
  ASSERT_EQ(by_name.size(), 1u);
  EXPECT_EQ(by_name[0].id(), job);
  ASSERT_EQ(by_name[0].labels_size(), 2);
  EXPECT_EQ(by_name[0].labels(1).key(), "owner");
  EXPECT_EQ(parse_jobs_json(pipeflow({"jobs", "--label", "owner=ana", "-o", "json"}).out).size(), 3u);
  const auto campaign = parse_jobs_json(pipeflow({"jobs", "--label", "campaign=seeds", "-o", "json"}).out);
  ASSERT_EQ(campaign.size(), 2u);
  for (const v1::Job& point : campaign) EXPECT_EQ(point.sweep_id(), sweep);
  EXPECT_EQ(parse_jobs_json(pipeflow({"jobs", "--sweep", "tiny-study", "-o", "json"}).out).size(), 2u);
  const auto csv = csv_rows(pipeflow({"jobs", "--name", "smoke", "-o", "csv"}).out);
  ASSERT_EQ(csv.size(), 1u);
  EXPECT_EQ(csv[0].at("name"), "smoke");
  EXPECT_EQ(csv[0].at("labels"), "note=first try, owner=ana");

  // The sweeps, and a study by the sweep's name.
  const auto sweeps = parse_sweeps_json(pipeflow({"sweeps", "-o", "json"}).out);
  ASSERT_EQ(sweeps.size(), 1u);
  EXPECT_EQ(sweeps[0].id(), sweep);
  EXPECT_EQ(sweeps[0].name(), "tiny-study");
  EXPECT_EQ(sweeps[0].points(), 2u);
  EXPECT_EQ(sweeps[0].counts().succeeded(), 2u);
  EXPECT_GT(sweeps[0].created_at().seconds(), 0);
  const CommandResult table = pipeflow({"sweeps", "--label", "campaign=seeds"});
  EXPECT_TRUE(contains(table.out, sweep) && contains(table.out, "tiny-study") && contains(table.out, "2 succeeded"))
      << table.out;
  EXPECT_FALSE(contains(pipeflow({"sweeps", "--label", "owner=bob"}).out, sweep));
  EXPECT_EQ(pipeflow({"study", "tiny-study", "-o", "csv"}).exit_code, 0);
  // cancel and retry take the name too: the server answers for the sweep it names, all of whose jobs are done.
  for (const char* command : {"cancel", "retry"}) {
    const CommandResult by_name = pipeflow({command, "tiny-study"});
    EXPECT_EQ(by_name.exit_code, 4) << by_name.err;
    EXPECT_TRUE(contains(by_name.err, sweep)) << command << ": " << by_name.err;
    EXPECT_EQ(pipeflow({command, "no-such-study"}).exit_code, 3) << command;
  }

  // Bad names and labels are bad input; a sweep's name is taken once.
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"--name", "two words"}, {"--name", "j7"}, {"--label", "no-value"},
        {"--label", "bad key=1"}, {"--label", "k=1", "--label", "k=2"}}) {
    std::vector<std::string> arguments{"submit", scene};
    arguments.insert(arguments.end(), bad.begin(), bad.end());
    const CommandResult refused = pipeflow(arguments);
    EXPECT_EQ(refused.exit_code, 2) << bad.back() << ": " << refused.err;
  }
  const CommandResult taken = pipeflow({"sweep", sweep_file, "--name", "tiny-study", "--force"});
  EXPECT_EQ(taken.exit_code, 4) << taken.err;
  EXPECT_TRUE(contains(taken.err, "tiny-study") && contains(taken.err, sweep)) << taken.err;

  // Deleting: the job and its file; a sweep's job only with its sweep; then the sweep with its files.
  const std::filesystem::path job_file = stored_result(server.data_dir(), job);
  ASSERT_TRUE(std::filesystem::exists(job_file));
  const CommandResult deleted = pipeflow({"delete", job, "-o", "json"});
  ASSERT_EQ(deleted.exit_code, 0) << deleted.err;
  v1::DeleteResponse response;
  const std::string object = trimmed(deleted.out).substr(1, trimmed(deleted.out).size() - 2);  // [ {...} ]
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(object, &response).ok()) << deleted.out;
  EXPECT_EQ(response.id(), job);
  EXPECT_EQ(response.jobs(), 1u);
  EXPECT_EQ(response.files(), 1u);
  EXPECT_FALSE(std::filesystem::exists(job_file));
  EXPECT_EQ(pipeflow({"show", job}).exit_code, 3);
  EXPECT_EQ(pipeflow({"delete", job}).exit_code, 3) << "deleted already";
  EXPECT_EQ(stored_files(server.data_dir()).size(), 2u) << "the sweep's two result files";
  const CommandResult point = pipeflow({"delete", campaign[0].id()});
  EXPECT_EQ(point.exit_code, 4) << point.err;
  EXPECT_TRUE(contains(point.err, "only with its sweep")) << point.err;
  const CommandResult sweep_deleted = pipeflow({"delete", "--sweep", "tiny-study"});
  ASSERT_EQ(sweep_deleted.exit_code, 0) << sweep_deleted.err;
  EXPECT_TRUE(stored_files(server.data_dir()).empty());
  EXPECT_EQ(trimmed(pipeflow({"sweeps", "-o", "json"}).out), "[]");
  EXPECT_EQ(trimmed(pipeflow({"jobs", "-o", "json"}).out), "[]");
  EXPECT_EQ(pipeflow({"study", sweep}).exit_code, 3);
  EXPECT_EQ(pipeflow({"delete", "--sweep", "tiny-study"}).exit_code, 3) << "its name is no sweep's any more";
  EXPECT_EQ(pipeflow({"delete", "j999"}).exit_code, 3);
  EXPECT_EQ(pipeflow({"delete"}).exit_code, 2) << "nothing named";

  // A job that runs long: refused while it runs unless forced; its worker gives it up and runs the next.
  const CommandResult long_run = pipeflow({"submit", scene, "--set", "run.duration=100", "--name", "long"});
  ASSERT_EQ(long_run.exit_code, 0) << long_run.err;
  const std::string long_job = trimmed(long_run.out);
  const auto running = [&] {
    const auto listed = parse_jobs_json(pipeflow({"jobs", "--name", "long", "-o", "json"}).out);
    return listed.size() == 1 && listed[0].state() == v1::RUNNING;
  };
  ASSERT_TRUE(wait_until(running, std::chrono::seconds(30))) << server.log();
  const CommandResult unfinished = pipeflow({"delete", long_job});
  EXPECT_EQ(unfinished.exit_code, 4) << unfinished.err;
  EXPECT_TRUE(contains(unfinished.err, "queued or running")) << unfinished.err;
  EXPECT_EQ(pipeflow({"delete", "--force", long_job}).exit_code, 0);
  EXPECT_EQ(pipeflow({"show", long_job}).exit_code, 3);
  const CommandResult next = pipeflow({"submit", scene, "--set", "seed=21"});
  ASSERT_EQ(next.exit_code, 0) << next.err;
  const std::filesystem::path worker_log = server.data_dir() / "logs" / "worker-1.log";
  EXPECT_EQ(pipeflow({"watch", trimmed(next.out)}).exit_code, 0) << server.log() << read_text(worker_log);
  EXPECT_TRUE(contains(read_text(worker_log), "abandoning the attempt")) << read_text(worker_log);

  kill_server_and_expect_its_local_workers_to_exit(server);
}

TEST(ServiceCli, EveryProgramsVersionNamesTheSameCodeIdentity) {
  ScratchDir dir;
  std::string identity;
  for (const auto& [program, name] : {std::pair{PIPEFLOW_CLIENT, "pipeflow"}, std::pair{PIPEFLOW_SERVER, "pipeflow-server"},
                                       std::pair{PIPEFLOW_WORKER, "pipeflow-worker"}}) {
    const CommandResult version = run_command({program, "--version"}, dir / name);
    EXPECT_EQ(version.exit_code, 0) << version.err;
    ASSERT_TRUE(version.out.starts_with(std::string(name) + " 0.1.0 (code 0.1.0+")) << version.out;
    const std::string code = version.out.substr(version.out.find("(code "));
    if (identity.empty()) identity = code;
    EXPECT_EQ(code, identity) << name << " was built from other sources";
  }
}

TEST(ServiceCli, NoServerListeningExitsWith5) {
  ScratchDir dir;
  Cli pipeflow(dir, "127.0.0.1:1");
  const CommandResult unreachable = pipeflow({"--server", "127.0.0.1:1", "--timeout", "2", "jobs"});
  EXPECT_EQ(unreachable.exit_code, 5) << unreachable.err;
  EXPECT_TRUE(contains(unreachable.err, "127.0.0.1:1")) << unreachable.err;
}

TEST(ServiceCli, AMistypedCommandIsNamedWithTheNearestOneAndExits2) {
  ScratchDir dir;
  Cli pipeflow(dir, "127.0.0.1:1");
  const CommandResult mistyped = pipeflow({"sumbit", "a.scene"});
  EXPECT_EQ(mistyped.exit_code, 2) << mistyped.err;
  EXPECT_TRUE(contains(mistyped.err, "pipeflow: unknown command 'sumbit'; did you mean 'submit'?")) << mistyped.err;
  const CommandResult after_options = pipeflow({"--timeout", "3", "wacth", "j1"});
  EXPECT_EQ(after_options.exit_code, 2) << after_options.err;
  EXPECT_TRUE(contains(after_options.err, "did you mean 'watch'?")) << after_options.err;
}

// One --set shortens a submitted run: the settle time that no longer fits is scaled with it in the scene
// submitted, which the server stores as the scene that runs.
TEST(ServiceCli, ShorteningASubmittedRunTakesOneSet) {
  ScratchDir dir;
  Server server(dir / "data");
  Cli pipeflow(dir, server.address());
  const std::string scene =
      dir.write("phased.scene", replaced(kTinyFlowScene, "measure {", "measure { settle_time: 0.0015")).string();
  const CommandResult submitted = pipeflow({"submit", scene, "--set", "run.duration=0.001"});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  EXPECT_TRUE(contains(submitted.err, "measure.settle_time = 0.0015 s does not fit")) << submitted.err;
  const CommandResult shown = pipeflow({"show", trimmed(submitted.out), "-o", "json"});
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_TRUE(contains(shown.out, "\"settle_time\":0.00075")) << shown.out;
}

// What a script runs after starting the server in the background: ping --wait returns once it answers.
TEST(ServiceCli, PingWaitsForAServerThatIsStarting) {
  ScratchDir dir;
  Server server(dir / "data");
  Cli pipeflow(dir, server.address());
  const CommandResult up = pipeflow({"ping"});
  EXPECT_EQ(up.exit_code, 0) << up.err;
  EXPECT_TRUE(contains(up.err, server.address() + " answers")) << up.err;

  server.stop();
  EXPECT_EQ(pipeflow({"ping"}).exit_code, 5);
  const CommandResult gave_up = pipeflow({"ping", "--wait", "0.5"});
  EXPECT_EQ(gave_up.exit_code, 5) << gave_up.err;
  EXPECT_TRUE(contains(gave_up.err, "no answer from " + server.address() + " within --wait 0.5 s")) << gave_up.err;

  std::optional<CommandResult> waited;
  std::thread ping([&] { waited = pipeflow({"ping", "--wait", "120"}); });
  std::this_thread::sleep_for(std::chrono::seconds(1));  // so that the first tries find no server
  server.start(server.address());
  ping.join();
  EXPECT_EQ(waited->exit_code, 0) << waited->err;
}

// The three programs give usage errors one exit code, 2 (common/exit_codes.h), and --help 0.
TEST(ServiceCli, UsageErrorsExitWith2InEveryProgram) {
  ScratchDir dir;
  const std::vector<std::vector<std::string>> usage_errors = {
      {PIPEFLOW_CLIENT},
      {PIPEFLOW_CLIENT, "submit"},
      {PIPEFLOW_CLIENT, "watch", "j1", "--for", "-1"},
      {PIPEFLOW_CLIENT, "jobs", "--no-such-option"},
      {PIPEFLOW_WORKER},
      {PIPEFLOW_WORKER, "run"},
      {PIPEFLOW_WORKER, "run", "a.scene", "--threads", "0"},
      {PIPEFLOW_WORKER, "serve"},
      {PIPEFLOW_WORKER, "serve", "--server", "127.0.0.1:1", "--threads", "3", "--threads-per-job", "2"},
      {PIPEFLOW_WORKER, "xdmf"},
      {PIPEFLOW_SERVER},
      {PIPEFLOW_SERVER, "--data", (dir / "data").string(), "--lease", "1"},
      {PIPEFLOW_SERVER, "--data", (dir / "data").string(), "extra"}};
  int call = 0;
  for (const auto& arguments : usage_errors) {
    const CommandResult result =
        run_command(arguments, dir / ("usage-" + std::to_string(++call)), {}, std::chrono::seconds(20));
    EXPECT_EQ(result.exit_code, 2) << arguments[0] << " (call " << call << "): " << result.err;
  }
  for (const char* program : {PIPEFLOW_CLIENT, PIPEFLOW_WORKER, PIPEFLOW_SERVER})
    EXPECT_EQ(run_command({program, "--help"}, dir / "help", {}, std::chrono::seconds(20)).exit_code, 0) << program;
}

// A scheme is refused before any call, from --server or PIPEFLOW_SERVER alike, without the resolver's words.
TEST(ServiceCli, AServerAddressWithASchemeIsAUsageError) {
  ScratchDir dir;
  Cli from_environment(dir, "http://127.0.0.1:50051");
  for (const CommandResult& refused :
       {from_environment({"jobs"}), from_environment({"--server", "https://127.0.0.1:1", "jobs"})}) {
    EXPECT_EQ(refused.exit_code, 2) << refused.err;
    EXPECT_TRUE(contains(refused.err, "has a scheme")) << refused.err;
    EXPECT_FALSE(contains(refused.err, "DNS")) << refused.err;
  }
  EXPECT_TRUE(contains(from_environment({"jobs"}).err, "PIPEFLOW_SERVER='http://127.0.0.1:50051'"));
  const CommandResult worker = run_command({PIPEFLOW_WORKER, "serve", "--server", "http://127.0.0.1:1"},
                                           dir / "worker", {}, std::chrono::seconds(20));
  EXPECT_EQ(worker.exit_code, 2) << worker.err;
  EXPECT_TRUE(contains(worker.err, "has a scheme")) << worker.err;
}

// Loopback is what the address resolves to (127.0.0.0/8, ::1), not how its name begins.
TEST(ServiceCli, ServerRefusesANonLoopbackAddressWithoutTls) {
  ScratchDir dir;
  for (const std::string listen : {"0.0.0.0:0", "127.example.invalid:0"}) {
    const CommandResult server = run_command(
        {PIPEFLOW_SERVER, "--data", (dir / "data").string(), "--listen", listen}, dir / "server", {},
        std::chrono::seconds(30));
    EXPECT_EQ(server.exit_code, 2) << listen << ": " << server.err;
    EXPECT_TRUE(contains(server.err, "not a loopback address")) << server.err;
  }
}

TEST(ServiceCli, ClientTokenOpensThePipeflowServiceAndWorkerTokenOnlyTheWorkerService) {
  ScratchDir dir;
  const std::string client_token = dir.write_secret("client.token", "client-secret\n").string();
  const std::string worker_token = dir.write_secret("worker.token", "worker-secret\n").string();
  Server server(dir / "data", {"--token-file", client_token, "--worker-token-file", worker_token});
  auto worker = start_worker(server.address(), dir / "worker.log", {"--token-file", worker_token});
  Cli pipeflow(dir, server.address());
  const std::string scene = dir.write("tiny.scene", kTinyFlowScene).string();

  const CommandResult anonymous = pipeflow({"jobs"});
  EXPECT_EQ(anonymous.exit_code, 6) << anonymous.err;
  EXPECT_TRUE(contains(anonymous.err, "UNAUTHENTICATED")) << anonymous.err;

  // ping waits for a server that cannot be reached, not for one that refuses the token.
  const CommandResult anonymous_ping = pipeflow({"ping", "--wait", "20"});
  EXPECT_EQ(anonymous_ping.exit_code, 6) << anonymous_ping.err;
  EXPECT_EQ(pipeflow({"--token-file", client_token, "ping"}).exit_code, 0);

  const CommandResult as_worker = pipeflow({"--token-file", worker_token, "submit", scene});
  EXPECT_EQ(as_worker.exit_code, 6) << as_worker.err;
  EXPECT_TRUE(contains(as_worker.err, "PERMISSION_DENIED")) << as_worker.err;

  const CommandResult submitted = pipeflow({"--token-file", client_token, "submit", scene});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const CommandResult watched = pipeflow({"--token-file", client_token, "watch", trimmed(submitted.out)});
  EXPECT_EQ(watched.exit_code, 0) << watched.err << read_text(dir / "worker.log");
}

// A token file that its group or others may read or write is refused before anything connects: exit 2
// with a message that names the file and the chmod that fixes it (the worker's side is in
// tests/worker/cli_test.cpp).
TEST(ServiceCli, ServerAndClientRefuseATokenFileOthersMayRead) {
  ScratchDir dir;
  const std::filesystem::path token = dir.write("client.token", "client-secret\n");
  const auto expect_refused = [&](const CommandResult& result) {
    EXPECT_EQ(result.exit_code, 2) << result.err;
    EXPECT_TRUE(contains(result.err, "the token file " + token.string() + " is open to others")) << result.err;
    EXPECT_TRUE(contains(result.err, "chmod 600 " + token.string())) << result.err;
  };
  for (const auto mode : {std::filesystem::perms::group_read, std::filesystem::perms::others_read,
                          std::filesystem::perms::others_write}) {
    std::filesystem::permissions(token, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write | mode);
    expect_refused(run_command({PIPEFLOW_SERVER, "--data", (dir / "data").string(), "--listen", "127.0.0.1:0",
                                "--token-file", token.string()},
                               dir / "server", {}, std::chrono::seconds(30)));
    expect_refused(run_command({PIPEFLOW_CLIENT, "--server", "127.0.0.1:1", "--token-file", token.string(), "jobs"},
                               dir / "client", {}, std::chrono::seconds(30)));
  }
  // The worker token too; the client token alone is fine.
  const std::filesystem::path worker_token = dir.write("worker.token", "worker-secret\n");
  std::filesystem::permissions(token, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  const CommandResult server =
      run_command({PIPEFLOW_SERVER, "--data", (dir / "data").string(), "--listen", "127.0.0.1:0", "--token-file",
                   token.string(), "--worker-token-file", worker_token.string()},
                  dir / "server", {}, std::chrono::seconds(30));
  EXPECT_EQ(server.exit_code, 2) << server.err;
  EXPECT_TRUE(contains(server.err, "chmod 600 " + worker_token.string())) << server.err;
}

TEST(ServiceCli, TlsServerIsReachedWithItsCertificateOnly) {
  const std::string openssl = find_on_path("openssl");
  // deploy/install-deps.sh installs openssl, so a machine without it is set up wrong: fail, not skip.
  ASSERT_FALSE(openssl.empty()) << "openssl is not on PATH (deploy/install-deps.sh installs it)";
  ScratchDir dir;
  const std::string key = (dir / "key.pem").string(), certificate = (dir / "cert.pem").string();
  const CommandResult generated =
      run_command({openssl, "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", key, "-out", certificate,
                   "-days", "1", "-subj", "/CN=localhost", "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"},
                  dir / "openssl");
  ASSERT_EQ(generated.exit_code, 0) << generated.err;
  const std::string token = dir.write_secret("client.token", "client-secret\n").string();
  // Its local worker connects over TLS too, with the server's certificate as its CA.
  Server server(dir / "data",
                {"--tls-cert", certificate, "--tls-key", key, "--token-file", token, "--local-workers", "1"});
  Cli pipeflow(dir, server.address());

  const CommandResult listed = pipeflow({"--tls-ca", certificate, "--token-file", token, "jobs"});
  EXPECT_EQ(listed.exit_code, 0) << listed.err;
  const CommandResult submitted = pipeflow(
      {"--tls-ca", certificate, "--token-file", token, "submit", dir.write("tiny.scene", kTinyFlowScene).string()});
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const CommandResult watched =
      pipeflow({"--tls-ca", certificate, "--token-file", token, "watch", trimmed(submitted.out)});
  EXPECT_EQ(watched.exit_code, 0) << watched.err << read_text(server.data_dir() / "logs" / "worker-1.log");

  const CommandResult plaintext = pipeflow({"--token-file", token, "--timeout", "5", "jobs"});
  EXPECT_EQ(plaintext.exit_code, 5) << plaintext.err;

  kill_server_and_expect_its_local_workers_to_exit(server);
}


// pipeflow tradeoff on a small flow: the deterministic errors (restitution at 1 m/s, the energy balance of
// an elastic collision) shrink as the timestep shrinks, and a softened material runs at the longer
// timestep it allows.
TEST(ServiceCli, TradeoffErrorsShrinkAsTheTimestepShrinks) {
  ScratchDir dir;
  Server server(dir / "data", {"--local-workers", "2"});
  Cli pipeflow(dir, server.address());
  const std::string scene = dir.write("flow.scene", R"(seed: 3
particles { fill_fraction: 0.15 }
pipe { diameter_ratio: 4 length: 0.01 }
run { duration: 0.02 }
measure { sample_interval: 0.0005 }
)").string();
  const std::filesystem::path frontier = dir / "frontier";
  const CommandResult result =
      pipeflow({"tradeoff", scene, "--seeds", "2", "-o", "csv", "--plot", frontier.string()});
  ASSERT_EQ(result.exit_code, 0) << result.err << server.log();
  std::map<std::string, std::map<std::string, std::string>> rows;
  for (auto& row : csv_rows(result.out)) rows[row.at("setting")] = row;
  const auto value = [&](const std::string& setting, const std::string& column) {
    const std::string& text = rows.at(setting).at(column);
    EXPECT_FALSE(text.empty()) << setting << " has no " << column << ":\n" << result.out;
    return text.empty() ? std::nan("") : std::stod(text);
  };
  const std::string reference = "reference (the scene as given)";
  ASSERT_EQ(rows.count(reference), 1u) << result.out;
  for (const auto& [setting, row] : rows) EXPECT_TRUE(row.at("failure").empty()) << setting << ": " << row.at("failure");

  // The reference at T_col/84: e within 1 % of the calibrated 0.5, its pairs within 0.1 % of their mean.
  EXPECT_NEAR(value(reference, "restitution"), 0.5, 0.005);
  EXPECT_LT(value(reference, "restitution_error"), 1e-3);
  EXPECT_EQ(value(reference, "Q_error"), 0);
  for (const std::string column : {"restitution_error", "energy_error"}) {
    EXPECT_GT(value("dt = T_col/30", column), value("dt = T_col/42", column)) << column;
    EXPECT_GT(value("dt = T_col/42", column), value("dt = T_col/60", column)) << column;
  }
  EXPECT_GT(value("dt = T_col/60", "energy_error"), value(reference, "energy_error"));
  // The skin changes the neighbour lists, not the contacts: the same collisions, the same e.
  EXPECT_EQ(value("skin 0.6 d", "restitution_error"), value(reference, "restitution_error"));
  EXPECT_EQ(value("skin 0.6 d", "timestep"), value(reference, "timestep"));
  // T_col and the timestep grow as Y^(-2/5).
  EXPECT_NEAR(value("Y / 100, dt = T_col(Y)/84", "timestep") / value(reference, "timestep"), std::pow(100.0, 0.4), 1e-3);
  for (const auto& [setting, row] : rows) EXPECT_GT(value(setting, "cost"), 0) << setting;

  // The reference itself is within 0.02 in every error, so one setting always is: the conclusion names it.
  for (const std::string column : {"restitution_error", "energy_error", "Q_error", "sigma_error"})
    EXPECT_LE(value(reference, column), 0.02) << column;
  EXPECT_TRUE(contains(result.err, "Cheapest within 0.02: ")) << result.err;
  EXPECT_EQ(read_text(frontier.string() + ".png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_TRUE(contains(read_text(frontier.string() + ".svg"), "<svg"));
  EXPECT_EQ(read_text(frontier.string() + ".pdf").substr(0, 5), "%PDF-");
  // The frontier's points as CSV, each named by its setting (quoted where the name holds a comma).
  const std::string points = read_text(frontier.string() + ".csv");
  EXPECT_TRUE(points.starts_with("series,wall-clock s per simulated s,relative error against the reference,")) << points;
  EXPECT_TRUE(contains(points, ",dt = T_col/30\n")) << points;
  EXPECT_TRUE(contains(points, ",\"Y / 100, dt = T_col(Y)/84\"\n")) << points;

  // Run again: every scene has a stored result, nothing is queued.
  const CommandResult again = pipeflow({"tradeoff", scene, "--seeds", "2", "-o", "csv"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, result.out);
  // As JSON: the same comparison as a pipeflow.v1.Tradeoff, the conclusion's cheapest setting named.
  const CommandResult json = pipeflow({"tradeoff", scene, "--seeds", "2", "-o", "json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  v1::Tradeoff tradeoff;
  ASSERT_TRUE(google::protobuf::util::JsonStringToMessage(json.out, &tradeoff).ok()) << json.out;
  ASSERT_EQ(static_cast<std::size_t>(tradeoff.settings_size()), rows.size()) << json.out;
  EXPECT_EQ(tradeoff.settings(0).setting(), reference);
  EXPECT_EQ(tradeoff.settings(0).mass_flux_error(), 0);
  for (const v1::TradeoffSetting& setting : tradeoff.settings())
    EXPECT_EQ(setting.cost(), value(setting.setting(), "cost")) << setting.setting();
  EXPECT_EQ(tradeoff.tolerance(), 0.02);
  EXPECT_TRUE(contains(json.err, "Cheapest within 0.02: " + tradeoff.cheapest() + ",")) << json.err;
}

}  // namespace
}  // namespace pipeflow::testing
