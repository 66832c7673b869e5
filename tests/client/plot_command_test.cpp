// pipeflow plot RUN.h5 as a user runs it, on a file of pipeflow-worker run (no server): the PNG, SVG,
// PDF and CSV of each figure, the CSV's rows the run file's data, and an output directory that is not
// there an error with exit 2 rather than PLplot's abort.
#include <gtest/gtest.h>

#include <sstream>

#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "service/service_harness.h"
#include "support/test_support.h"

namespace pipeflow::testing {
namespace {

// Every number of a CSV file but its header line, row by row.
std::vector<std::vector<double>> csv_numbers(const std::filesystem::path& path, std::string& header) {
  std::istringstream lines(read_text(path));
  std::getline(lines, header);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(lines, line);) {
    std::vector<double>& row = rows.emplace_back();
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) row.push_back(std::stod(field));
  }
  return rows;
}

class PlotCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    const CommandResult ran = run_command({PIPEFLOW_WORKER, "run", dir_.write("tiny.scene", kTinyFlowScene).string(),
                                           "--out", run_file_.string()},
                                          dir_ / "worker");
    ASSERT_EQ(ran.exit_code, 0) << ran.err;
  }
  CommandResult plot(const std::string& stem) {
    return run_command({PIPEFLOW_CLIENT, "plot", run_file_.string(), "-o", stem}, dir_ / "plot");
  }

  ScratchDir dir_;
  std::filesystem::path run_file_ = dir_ / "run.h5";
};

TEST_F(PlotCommand, WritesEachFigureAsPngSvgPdfAndItsDataAsCsv) {
  std::filesystem::create_directories(dir_ / "figures");
  const std::string stem = (dir_ / "figures" / "run").string();
  const CommandResult plotted = plot(stem);
  ASSERT_EQ(plotted.exit_code, 0) << plotted.err;
  std::string listed;
  for (const char* figure : {"-packing_fraction", "-mass_flux", "-kinetic_energy"})
    for (const char* extension : {".png", ".svg", ".pdf", ".csv"}) listed += stem + figure + extension + "\n";
  EXPECT_EQ(plotted.out, listed);
  EXPECT_EQ(read_text(stem + "-mass_flux.png").substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(read_text(stem + "-mass_flux.pdf").substr(0, 5), "%PDF-");
  EXPECT_TRUE(read_text(stem + "-mass_flux.svg").find("</svg>") != std::string::npos);

  // phi(t, z): a row per sample, its time and then a column per slab, as the run file holds them.
  const runfile::RunFile run(run_file_);
  const runfile::TimeSeries phi = runfile::observable(runfile::kPackingFraction);
  const runfile::RunFile::Array values = run.read(phi.value());
  const std::vector<double> times = run.read(phi.time()).values;
  const std::size_t slabs = values.shape.at(1);
  std::string header;
  const auto rows = csv_numbers(stem + "-packing_fraction.csv", header);
  EXPECT_TRUE(header.starts_with("t [s],phi at z = ")) << header;
  EXPECT_EQ(std::count(header.begin(), header.end(), ','), static_cast<std::ptrdiff_t>(slabs));
  ASSERT_EQ(rows.size(), times.size());
  ASSERT_GT(rows.size(), 5u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i].size(), slabs + 1);
    EXPECT_EQ(rows[i][0], times[i]);
    for (std::size_t k = 0; k < slabs; ++k) ASSERT_EQ(rows[i][k + 1], values.values[i * slabs + k]) << i << ", " << k;
  }

  // The kinetic energy: translational and rotational summed.
  const auto energy = csv_numbers(stem + "-kinetic_energy.csv", header);
  EXPECT_EQ(header, "t [s],E_kin [J]");
  const auto translational = run.read(runfile::observable(runfile::kKineticEnergyTranslational).value()).values;
  const auto rotational = run.read(runfile::observable(runfile::kKineticEnergyRotational).value()).values;
  ASSERT_EQ(energy.size(), translational.size());
  for (std::size_t i = 0; i < energy.size(); ++i) {
    EXPECT_EQ(energy[i][0], times[i]);
    EXPECT_EQ(energy[i][1], translational[i] + rotational[i]);
    EXPECT_GT(energy[i][1], 0);
  }
}

TEST_F(PlotCommand, AnOutputDirectoryThatIsNotThereIsExit2NotAPlplotAbort) {
  const CommandResult plotted = plot((dir_ / "missing" / "run").string());
  EXPECT_EQ(plotted.exit_code, 2) << plotted.err;
  EXPECT_EQ(plotted.err, "pipeflow: cannot write the figures " + (dir_ / "missing" / "run").string() + "*: " +
                             (dir_ / "missing").string() + " does not exist\n");
  EXPECT_EQ(plotted.out, "");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "missing"));
}

}  // namespace
}  // namespace pipeflow::testing
