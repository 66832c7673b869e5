// The HDF5 run file: its H5MD layout read back with the HDF5 C API, its values against the summary,
// and the reader's refusal of unknown versions. The layout tests (and the fake files) spell the paths
// out on purpose: they hold the file to the layout documented in README and h5md_format.h, which a
// test through the names would follow wherever they moved. The others read through the names.
#include "runfile/run_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <map>
#include <numeric>
#include <regex>
#include <set>
#include <sstream>

#include "identity/code_identity.h"
#include "runfile/h5_handle.h"
#include "runfile/h5md_format.h"
#include "local_run.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace pipeflow::runfile {
namespace {

using testing::ScratchDir;

v1::RunSummary run_tiny(const ScratchDir& dir, const std::vector<std::string>& overrides = {}) {
  v1::Scene scene = scene::parse_scene(testing::kTinyFlowScene, "tiny", false);
  for (const std::string& o : overrides) scene::apply_override(scene, o);
  worker::LocalRunOptions options;
  options.output = dir / "run.h5";
  options.save_scene = dir / "state.scene";
  options.origin = "tiny";
  return *worker::run_local(scene::prepare_scene(scene), options);
}

std::vector<hsize_t> shape_of(hid_t file, const char* path) {
  const h5::Dataset dataset(H5Dopen2(file, path, H5P_DEFAULT), std::string("open ") + path);
  const h5::Dataspace space(H5Dget_space(dataset.get()), "space");
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

std::vector<int> int_attribute(hid_t file, const char* object, const char* name) {
  const h5::Attribute attribute(H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT), name);
  const h5::Dataspace space(H5Aget_space(attribute.get()), "space");
  std::vector<int> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
  h5::check(H5Aread(attribute.get(), H5T_NATIVE_INT, values.data()), name);
  return values;
}

std::string string_attribute(hid_t file, const char* object, const char* name) {
  const h5::Attribute attribute(H5Aopen_by_name(file, object, name, H5P_DEFAULT, H5P_DEFAULT), name);
  const h5::Datatype type(H5Aget_type(attribute.get()), "type");
  std::string value(H5Tget_size(type.get()), '\0');
  h5::check(H5Aread(attribute.get(), type.get(), value.data()), name);
  return value.substr(0, value.find('\0'));
}

bool has_link(hid_t file, const char* path) { return H5Lexists(file, path, H5P_DEFAULT) > 0; }

double mean(const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }

TEST(RunFile, HasTheH5mdLayout) {
  ScratchDir dir;
  const v1::RunSummary summary = run_tiny(dir);
  ASSERT_TRUE(std::filesystem::exists(dir / "run.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir / "run.h5.partial"));  // renamed once complete

  const h5::File file(H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open");
  const hid_t f = file.get();
  EXPECT_EQ(int_attribute(f, "/", "pipeflow_format_version"), std::vector<int>{1});
  EXPECT_EQ(int_attribute(f, "h5md", "version"), (std::vector<int>{1, 1}));
  EXPECT_EQ(string_attribute(f, "h5md/creator", "name"), "pipeflow-worker");
  // The code the result is of, twice: where H5MD tools look, and under pipeflow's own name.
  EXPECT_EQ(string_attribute(f, "h5md/creator", "version"), code_identity());
  EXPECT_EQ(string_attribute(f, "/", "pipeflow_code_identity"), code_identity());
  EXPECT_FALSE(string_attribute(f, "h5md/author", "name").empty());
  EXPECT_EQ(int_attribute(f, "particles/grains/box", "dimension"), std::vector<int>{3});
  EXPECT_TRUE(has_link(f, "particles/grains/box/edges"));
  EXPECT_FALSE(has_link(f, "particles/beads"));  // no texture

  // Snapshots every 1 ms of a 2 ms run, plus the final state.
  const auto N = static_cast<hsize_t>(summary.particles());
  EXPECT_EQ(N, 30u);  // Vf 0.15 of a 4 d x 10 mm pipe
  const std::int64_t every = std::llround(1e-3 / summary.timestep());
  const auto snapshots = static_cast<hsize_t>(summary.steps() / every + 1 + (summary.steps() % every != 0));
  for (const char* element : {"position", "velocity", "angular_velocity", "image"}) {
    const std::string group = std::string("particles/grains/") + element;
    EXPECT_EQ(shape_of(f, (group + "/value").c_str()), (std::vector<hsize_t>{snapshots, N, 3})) << element;
    EXPECT_EQ(shape_of(f, (group + "/step").c_str()), std::vector<hsize_t>{snapshots}) << element;
    EXPECT_EQ(shape_of(f, (group + "/time").c_str()), std::vector<hsize_t>{snapshots}) << element;
  }

  const auto samples = static_cast<hsize_t>(summary.samples());  // settle time 0: every sample counts
  // Every 0.2 ms from 0 to 2 ms, and the final state where the steps do not divide evenly.
  const std::int64_t sample_every = std::llround(2e-4 / summary.timestep());
  EXPECT_EQ(samples, static_cast<hsize_t>(summary.steps() / sample_every + 1 + (summary.steps() % sample_every != 0)));
  for (const char* series :
       {"kinetic_energy_translational", "kinetic_energy_rotational", "elastic_energy", "gravity_work",
        "mean_axial_velocity", "mass_flux", "mass_flux_z0", "seam_flux"}) {
    const std::string group = std::string("observables/") + series;
    EXPECT_EQ(shape_of(f, (group + "/value").c_str()), std::vector<hsize_t>{samples}) << series;
    EXPECT_EQ(shape_of(f, (group + "/step").c_str()), std::vector<hsize_t>{samples}) << series;
  }
  const auto slabs = static_cast<hsize_t>(std::llround(0.01 / 1.2e-3));
  for (const char* field : {"packing_fraction", "axial_velocity", "slab_mass_flux"})
    EXPECT_EQ(shape_of(f, (std::string("observables/") + field + "/value").c_str()),
              (std::vector<hsize_t>{samples, slabs}))
        << field;
  EXPECT_EQ(shape_of(f, "observables/slab_centres"), std::vector<hsize_t>{slabs});
  EXPECT_EQ(shape_of(f, "observables/slab_edges"), std::vector<hsize_t>{slabs + 1});
  for (const char* parameter : {"parameters/scene_given", "parameters/scene", "parameters/scene_json",
                                "parameters/effects", "parameters/derived/timestep",
                                "parameters/derived/particle_particle/a_n"})
    EXPECT_TRUE(has_link(f, parameter)) << parameter;
}

TEST(RunFile, ValuesMatchTheSummary) {
  ScratchDir dir;
  const v1::RunSummary summary = run_tiny(dir);
  const RunFile file(dir / "run.h5");
  EXPECT_EQ(file.format_version(), 1);

  EXPECT_NEAR(mean(file.read(observable(kMassFlux).value()).values), summary.mass_flux(),
              1e-12 * std::abs(summary.mass_flux()));
  EXPECT_NEAR(mean(file.read(observable(kMassFluxZ0).value()).values), summary.mass_flux_z0(), 1e-15);
  EXPECT_NEAR(mean(file.read(observable(kMeanAxialVelocity).value()).values), summary.mean_axial_velocity(),
              1e-12);
  EXPECT_GT(summary.mean_axial_velocity(), 0);  // falling

  // Steps and times are shared by every series and agree with the timestep.
  const auto steps = file.read(observable(kMassFlux).step()).values;
  const auto times = file.read(observable(kPackingFraction).time()).values;
  EXPECT_EQ(steps, file.read(observable(kSeamFlux).step()).values);
  ASSERT_EQ(steps.size(), times.size());
  for (std::size_t k = 0; k < steps.size(); ++k) EXPECT_NEAR(times[k], steps[k] * summary.timestep(), 1e-15);
  EXPECT_EQ(file.read(snapshot(kPosition).step()).values.back(), summary.steps());

  // The slabs hold all the particle volume: their mean packing fraction is Vf = 0.15.
  const RunFile::Array phi = file.read(observable(kPackingFraction).value());
  const std::size_t slabs = phi.shape[1];
  for (std::size_t k = 0; k < phi.shape[0]; ++k)
    EXPECT_NEAR(std::accumulate(&phi.values[k * slabs], &phi.values[(k + 1) * slabs], 0.0) / slabs, 0.15,
                1e-9);

  // The first samples: at rest but for the radial agitation, energy (1/2) m v^2 of |v_r| <= 0.01 m/s.
  const double kinetic0 = file.read(observable(kKineticEnergyTranslational).value()).values.front();
  EXPECT_LE(kinetic0, 30 * 0.5 * 2.3977e-6 * 1e-4);

  EXPECT_DOUBLE_EQ(file.read(derived_value("timestep")).values.at(0), summary.timestep());
  EXPECT_NEAR(file.read(derived_value("a_n", "particle_particle")).values.at(0), 7.3124e-6, 0.0001e-6);
  EXPECT_NEAR(file.read(derived_value("a_t", "particle_wall")).values.at(0), 891.31, 0.01);
  EXPECT_EQ(file.read(derived_value("particles")).values.at(0), 30);
  EXPECT_EQ(file.read_strings(parameter(kEffects)),
            std::vector<std::string>(summary.effects().begin(), summary.effects().end()));
  EXPECT_EQ(file.read_strings(derived_value("timestep_rule")).at(0), summary.timestep_rule());
  const std::string given = file.read_strings(parameter(kSceneGiven)).at(0);
  const std::string resolved = file.read_strings(parameter(kScene)).at(0);
  EXPECT_NE(given.find("fill_fraction: 0.15"), std::string::npos) << given;
  EXPECT_EQ(given.find("young_modulus"), std::string::npos) << given;  // as given: no defaults
  EXPECT_NE(resolved.find("young_modulus: 100000000"), std::string::npos) << resolved;
  EXPECT_EQ(scene::parse_scene(resolved, "resolved", false).run().timestep(), summary.timestep());

  // The last snapshot is the saved state.
  const v1::Scene state = scene::read_scene_file(dir / "state.scene");
  const RunFile::Array position = file.read(snapshot(kPosition).value());
  const std::size_t last = (position.shape[0] - 1) * position.shape[1] * 3;
  ASSERT_EQ(state.particles().bodies_size(), 30);
  for (int i = 0; i < 30; ++i) {
    EXPECT_EQ(state.particles().bodies(i).position().x(), position.values[last + 3 * i]);
    EXPECT_EQ(state.particles().bodies(i).position().z(), position.values[last + 3 * i + 2]);
  }
}

// h5md/author: $PIPEFLOW_AUTHOR and $PIPEFLOW_AUTHOR_EMAIL where set; else the user the system knows,
// and no email.
TEST(RunFile, TheAuthorComesFromTheEnvironment) {
  ScratchDir dir;
  ::setenv("PIPEFLOW_AUTHOR", "Ada Lovelace", 1);
  ::setenv("PIPEFLOW_AUTHOR_EMAIL", "ada@example.org", 1);
  run_tiny(dir);
  ::unsetenv("PIPEFLOW_AUTHOR");
  ::unsetenv("PIPEFLOW_AUTHOR_EMAIL");
  {
    const h5::File file(H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open");
    EXPECT_EQ(string_attribute(file.get(), "h5md/author", "name"), "Ada Lovelace");
    EXPECT_EQ(string_attribute(file.get(), "h5md/author", "email"), "ada@example.org");
  }
  run_tiny(dir);
  const h5::File file(H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open");
  const std::string author = string_attribute(file.get(), "h5md/author", "name");
  EXPECT_FALSE(author.empty());
  EXPECT_NE(author, "unknown");
  EXPECT_EQ(H5Aexists_by_name(file.get(), "h5md/author", "email", H5P_DEFAULT), 0);
}

// parameters/scene_json is parameters/scene in protobuf's JSON mapping: read back, the same scene.
TEST(RunFile, HoldsTheSceneAsJson) {
  ScratchDir dir;
  run_tiny(dir);
  const RunFile file(dir / "run.h5");
  const std::string json = file.read_strings(parameter(kSceneJson)).at(0);
  EXPECT_NE(json.find("\"fill_fraction\": 0.15"), std::string::npos) << json;  // the text format's names
  const v1::Scene from_json = scene::parse_scene(json, "scene_json", true);
  EXPECT_EQ(scene::print_scene(from_json), file.read_strings(parameter(kScene)).at(0));
}

// observables/slab_centres and slab_edges: the z of the slabs of phi(t, z), <-v_z>(t, z) and mdot(t, z),
// equal slabs over [0, L).
TEST(RunFile, HoldsTheSlabPositions) {
  ScratchDir dir;
  run_tiny(dir);
  const RunFile file(dir / "run.h5");
  const std::uint64_t slabs = file.shape(observable(kPackingFraction).value()).at(1);
  const double length = 0.01;
  const RunFile::Array centres = file.read(path_in(kObservables, kSlabCentres));
  const RunFile::Array edges = file.read(path_in(kObservables, kSlabEdges));
  ASSERT_EQ(centres.shape, std::vector<std::uint64_t>{slabs});
  ASSERT_EQ(edges.shape, std::vector<std::uint64_t>{slabs + 1});
  EXPECT_EQ(edges.values.front(), 0.0);
  EXPECT_NEAR(edges.values.back(), length, 1e-15);
  for (std::uint64_t k = 0; k < slabs; ++k) {
    EXPECT_NEAR(centres.values[k], (edges.values[k] + edges.values[k + 1]) / 2, 1e-15) << k;
    EXPECT_NEAR(edges.values[k + 1] - edges.values[k], length / slabs, 1e-15) << k;
  }
  const h5::File h5(H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open");
  EXPECT_EQ(string_attribute(h5.get(), "observables/slab_centres", "unit"), "m");
  EXPECT_EQ(string_attribute(h5.get(), "observables/slab_edges", "unit"), "m");
}

// Every unit attribute of the file, by path: every link is visited, so that a dataset that several
// paths share (the time of the snapshots) is seen under each.
std::map<std::string, std::string> units_of(hid_t file) {
  std::map<std::string, std::string> units;
  const auto visit = [](hid_t group, const char* name, const H5L_info_t*, void* data) -> herr_t {
    if (H5Aexists_by_name(group, name, "unit", H5P_DEFAULT) > 0)
      (*static_cast<std::map<std::string, std::string>*>(data))[name] = string_attribute(group, name, "unit");
    return 0;
  };
  h5::check(H5Lvisit(file, H5_INDEX_NAME, H5_ITER_NATIVE, visit, &units), "visit the file");
  return units;
}

// H5MD's unit strings: an optional number first, then unit symbols separated by spaces, each at most
// once, with its power as a signed integer (or, for two derived values, a rational: "m-3/2").
TEST(RunFile, UnitsAreInH5mdsSyntax) {
  ScratchDir dir;
  run_tiny(dir, {"texture.helix.wavelength=0.005"});
  const h5::File file(H5Fopen((dir / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open");
  const std::map<std::string, std::string> units = units_of(file.get());
  const std::regex factor(R"(([A-Za-z]+)([+-][1-9]\d*(/[1-9]\d*)?)?)");
  for (const auto& [dataset, unit] : units) {
    std::set<std::string> symbols;
    std::istringstream in(unit);
    for (std::string piece; in >> piece;) {
      std::smatch match;
      EXPECT_TRUE(std::regex_match(piece, match, factor)) << dataset << ": \"" << unit << "\"";
      EXPECT_TRUE(symbols.insert(match[1]).second) << dataset << ": " << match[1] << " twice in \"" << unit << "\"";
    }
    EXPECT_FALSE(symbols.empty()) << dataset << ": an empty unit (a dimensionless dataset has none)";
  }
  const std::map<std::string, std::string> expected{
      {"particles/grains/position/value", "m"},       {"particles/grains/position/time", "s"},
      {"particles/grains/velocity/value", "m s-1"},   {"particles/grains/angular_velocity/value", "s-1"},
      {"particles/grains/mass", "kg"},                {"particles/grains/diameter", "m"},
      {"particles/grains/box/edges", "m"},            {"particles/beads/position", "m"},
      {"observables/mass_flux/value", "kg s-1"},      {"observables/axial_velocity/value", "m s-1"},
      {"observables/elastic_energy/value", "J"},      {"observables/slab_edges", "m"},
      {"parameters/derived/particle_inertia", "kg m+2"}, {"parameters/derived/particle_particle/rho_el", "N m-3/2"},
      {"parameters/derived/restitution_beta", "m-1/5 s+1/5"}};
  for (const auto& [dataset, unit] : expected) {
    ASSERT_TRUE(units.contains(dataset)) << dataset << " has no unit";
    EXPECT_EQ(units.at(dataset), unit) << dataset;
  }
  for (const char* dimensionless : {"observables/packing_fraction/value", "particles/grains/image/value"})
    EXPECT_FALSE(units.contains(dimensionless)) << dimensionless;
}

TEST(RunFile, RowsAreReadInPiecesAsInTheWhole) {
  ScratchDir dir;
  run_tiny(dir);
  const RunFile file(dir / "run.h5");
  const std::string phi = observable(kPackingFraction).value();
  const RunFile::Array whole = file.read(phi);
  ASSERT_EQ(file.shape(phi), whole.shape);
  const std::uint64_t rows = whole.shape.at(0), slabs = whole.shape.at(1);
  ASSERT_GE(rows, 3u);
  const RunFile::Array middle = file.read_rows(phi, 1, 2);
  EXPECT_EQ(middle.shape, (std::vector<std::uint64_t>{2, slabs}));
  EXPECT_EQ(middle.values, std::vector<double>(whole.values.begin() + static_cast<std::ptrdiff_t>(slabs),
                                               whole.values.begin() + static_cast<std::ptrdiff_t>(3 * slabs)));
  const RunFile::Array last = file.read_rows(phi, rows - 1, 10);
  EXPECT_EQ(last.shape, (std::vector<std::uint64_t>{1, slabs})) << "fewer where the rows end";
  EXPECT_EQ(file.read_rows(phi, rows, 10).shape, (std::vector<std::uint64_t>{0, slabs}));
}

TEST(RunFile, HoldsTheBeadsOfTheTextures) {
  ScratchDir dir;
  // A startup needs a smooth pipe or the pipe's own texture (other beads would appear among the
  // particles when it ends): the same helix during and after it.
  run_tiny(dir, {"texture.helix.wavelength=0.005", "run.startup.duration=0.0005",
                 "run.startup.texture.helix.wavelength=0.005"});
  const RunFile file(dir / "run.h5");
  // Helix: 44 beads per 5 mm over 10 mm.
  EXPECT_TRUE(file.exists("particles/beads/box/edges"));
  EXPECT_FALSE(file.exists("particles/beads/velocity"));  // the beads are fixed
  EXPECT_EQ(file.read("particles/beads/position").shape, (std::vector<std::uint64_t>{88, 3}));
  EXPECT_EQ(file.read("particles/startup_beads/position").shape, (std::vector<std::uint64_t>{88, 3}));
  EXPECT_NEAR(file.read("particles/beads/diameter").values.at(0), 0.1 * 4.8e-3, 1e-15);
  const auto effects = file.read_strings("parameters/startup_effects");
  EXPECT_NE(std::find(effects.begin(), effects.end(), "beads"), effects.end());
  // The saved state, among the helix's beads, loads again: its contacts overlap less than the limit.
  EXPECT_EQ(scene::prepare_scene(scene::read_scene_file(dir / "state.scene")).spec.bodies.size(), 30u);
}

void write_fake_run_file(const std::filesystem::path& path, int format_version) {
  const h5::File file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create");
  const h5::Dataspace scalar(H5Screate(H5S_SCALAR), "scalar");
  const h5::Attribute version(H5Acreate2(file.get(), "pipeflow_format_version", H5T_NATIVE_INT, scalar.get(),
                                         H5P_DEFAULT, H5P_DEFAULT),
                              "attribute");
  h5::check(H5Awrite(version.get(), H5T_NATIVE_INT, &format_version), "write");
}

TEST(RunFile, RefusesAnUnknownVersion) {
  ScratchDir dir;
  write_fake_run_file(dir / "future.h5", 99);
  try {
    RunFile file(dir / "future.h5");
    FAIL() << "opened";
  } catch (const RunFileError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 99; this reader knows version 1"), std::string::npos)
        << e.what();
  }
}

TEST(RunFile, RefusesFilesThatAreNotRunFiles) {
  ScratchDir dir;
  {
    const h5::File plain(H5Fcreate((dir / "plain.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                         "create");
  }
  EXPECT_THROW(RunFile(dir / "plain.h5"), RunFileError);
  dir.write("text.h5", "not hdf5");
  EXPECT_THROW(RunFile(dir / "text.h5"), RunFileError);
}

}  // namespace
}  // namespace pipeflow::runfile
