#include "runfile/h5md_writer.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <optional>
#include <set>

#include "runfile/h5_handle.h"
#include "runfile/h5md_format.h"

namespace pipeflow::runfile {

namespace {
using h5::check;

static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double), "positions are written as [N,3] doubles");

// Chunks of about this size: small enough for one snapshot or a few hundred samples per chunk; and no
// more rows than the run will write, since HDF5 fills a new chunk's buffer at its first write: 64 KB
// chunks for the 13 samples of a 230-sphere benchmark run cost 233 page faults and 2.9 ms of its 48.
constexpr std::size_t kChunkBytes = 64 * 1024;
// Chunks are compressed: shuffle, then deflate at this level. The slab fields, most of a run file,
// shrink to 25-85 % (packing fraction the most); levels above 4 gain under 1 % more, the shuffle 0.1 %
// (examples/df3.5-helix25-short.scene, README "The HDF5 run file").
constexpr unsigned kDeflateLevel = 4;
// An open file is flushed at most this often, so that a crash loses little and writing stays cheap.
constexpr auto kFlushEvery = std::chrono::seconds(2);

h5::Dataspace scalar_space() { return {H5Screate(H5S_SCALAR), "create a scalar dataspace"}; }

h5::Dataspace simple_space(const std::vector<hsize_t>& dims) {
  return {H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "create a dataspace"};
}

h5::Datatype string_type(std::size_t length) {
  h5::Datatype type(H5Tcopy(H5T_C_S1), "copy the string type");
  check(H5Tset_size(type.get(), std::max<std::size_t>(1, length)), "set a string length");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "set string padding");
  return type;
}

h5::Group create_group(hid_t parent, const std::string& name) {
  return {H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + name};
}

void write_attribute(hid_t object, const std::string& name, hid_t type, const h5::Dataspace& space,
                     const void* data) {
  h5::Attribute attribute(H5Acreate2(object, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                          "create attribute " + name);
  check(H5Awrite(attribute.get(), type, data), "write attribute " + name);
}

void write_attribute(hid_t object, const std::string& name, const std::string& value) {
  write_attribute(object, name, string_type(value.size()).get(), scalar_space(), value.data());
}

void write_attribute(hid_t object, const std::string& name, int value) {
  write_attribute(object, name, H5T_NATIVE_INT, scalar_space(), &value);
}

// Fixed-length strings, padded with NULs to the longest.
std::vector<char> padded(const std::vector<std::string>& strings, std::size_t& length) {
  length = 1;
  for (const std::string& s : strings) length = std::max(length, s.size());
  std::vector<char> buffer(std::max<std::size_t>(1, strings.size()) * length, '\0');
  for (std::size_t i = 0; i < strings.size(); ++i)
    std::copy(strings[i].begin(), strings[i].end(), &buffer[i * length]);
  return buffer;
}

void write_attribute(hid_t object, const std::string& name, const std::vector<std::string>& values) {
  std::size_t length = 0;
  const std::vector<char> buffer = padded(values, length);
  write_attribute(object, name, string_type(length).get(), simple_space({values.size()}), buffer.data());
}

h5::Dataset write_dataset(hid_t parent, const std::string& name, hid_t type, const h5::Dataspace& space,
                          const void* data) {
  h5::Dataset dataset(
      H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      "create dataset " + name);
  check(H5Dwrite(dataset.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write dataset " + name);
  return dataset;
}

void write_dataset(hid_t parent, const std::string& name, const std::string& text) {
  write_dataset(parent, name, string_type(text.size()).get(), scalar_space(), text.data());
}

void write_dataset(hid_t parent, const std::string& name, const std::vector<std::string>& values) {
  std::size_t length = 0;
  const std::vector<char> buffer = padded(values, length);
  write_dataset(parent, name, string_type(length).get(), simple_space({values.size()}), buffer.data());
}

void write_dataset(hid_t parent, const std::string& name, double value, const std::string& unit) {
  const h5::Dataset dataset = write_dataset(parent, name, H5T_NATIVE_DOUBLE, scalar_space(), &value);
  if (!unit.empty()) write_attribute(dataset.get(), kUnitAttribute, unit);
}

void write_dataset(hid_t parent, const std::string& name, const std::vector<double>& values, const std::string& unit) {
  const h5::Dataset dataset =
      write_dataset(parent, name, H5T_NATIVE_DOUBLE, simple_space({values.size()}), values.data());
  write_attribute(dataset.get(), kUnitAttribute, unit);
}

void write_dataset(hid_t parent, const std::string& name, const std::vector<Eigen::Vector3d>& vectors,
                   const std::string& unit) {
  const h5::Dataset dataset =
      write_dataset(parent, name, H5T_NATIVE_DOUBLE, simple_space({vectors.size(), 3}), vectors.data());
  write_attribute(dataset.get(), kUnitAttribute, unit);
}

// A chunked dataset that grows along its first axis by one row of row_shape values per append, about
// `rows` rows in all.
class GrowingDataset {
 public:
  GrowingDataset(hid_t parent, const std::string& name, hid_t type, const std::vector<hsize_t>& row_shape,
                 hsize_t rows)
      : name_(name), type_(type), dims_{0} {
    dims_.insert(dims_.end(), row_shape.begin(), row_shape.end());
    std::vector<hsize_t> max_dims = dims_, chunk = dims_;
    max_dims[0] = H5S_UNLIMITED;
    std::size_t row_bytes = H5Tget_size(type);
    for (hsize_t n : row_shape) row_bytes *= n;
    chunk[0] = std::clamp<hsize_t>(kChunkBytes / std::max<std::size_t>(1, row_bytes), 1, std::max<hsize_t>(1, rows));
    const h5::Dataspace space(H5Screate_simple(rank(), dims_.data(), max_dims.data()), "create a dataspace");
    const h5::PropertyList properties(H5Pcreate(H5P_DATASET_CREATE), "create dataset properties");
    check(H5Pset_chunk(properties.get(), rank(), chunk.data()), "set the chunks of " + name);
    check(H5Pset_shuffle(properties.get()), "set the shuffle filter of " + name);
    check(H5Pset_deflate(properties.get(), kDeflateLevel), "set the deflate filter of " + name);
    dataset_ = {
        H5Dcreate2(parent, name.c_str(), type, space.get(), H5P_DEFAULT, properties.get(), H5P_DEFAULT),
        "create dataset " + name};
  }

  // An existing dataset, to append to (a run continued from a checkpoint).
  GrowingDataset(hid_t parent, const std::string& name, hid_t type) : name_(name), type_(type) {
    dataset_ = {H5Dopen2(parent, name.c_str(), H5P_DEFAULT), "open dataset " + name};
    const h5::Dataspace space(H5Dget_space(dataset_.get()), "get the dataspace of " + name);
    dims_.resize(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
    if (dims_.empty() || H5Sget_simple_extent_dims(space.get(), dims_.data(), nullptr) < 0)
      throw h5::Error("HDF5: " + name + " is not a growing dataset");
  }

  void append(const void* row) {
    std::vector<hsize_t> start(dims_.size(), 0), count = dims_;
    start[0] = dims_[0];
    count[0] = 1;
    ++dims_[0];
    check(H5Dset_extent(dataset_.get(), dims_.data()), "extend dataset " + name_);
    const h5::Dataspace file_space(H5Dget_space(dataset_.get()), "get the dataspace of " + name_);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
          "select a row of " + name_);
    const h5::Dataspace memory_space = simple_space(count);
    check(H5Dwrite(dataset_.get(), type_, memory_space.get(), file_space.get(), H5P_DEFAULT, row),
          "write a row of " + name_);
  }

  hid_t id() const { return dataset_.get(); }

 private:
  int rank() const { return static_cast<int>(dims_.size()); }

  std::string name_;
  hid_t type_;  // a native type: not owned
  std::vector<hsize_t> dims_;
  h5::Dataset dataset_;
};

// H5MD time-dependent elements sampled together, each a group {step, time, value}: the first element
// holds step and time, the others hard-link to them (as H5MD allows). About `rows` samples in all.
class ElementGroup {
 public:
  ElementGroup(hid_t parent, hsize_t rows) : parent_(parent), rows_(rows) {}

  GrowingDataset& add(const std::string& name, hid_t type, const std::vector<hsize_t>& row_shape,
                      const std::string& unit) {
    const h5::Group& group = groups_.emplace_back(create_group(parent_, name));
    if (!step_) {
      step_.emplace(group.get(), kStep, H5T_NATIVE_INT64, std::vector<hsize_t>{}, rows_);
      time_.emplace(group.get(), kTime, H5T_NATIVE_DOUBLE, std::vector<hsize_t>{}, rows_);
      write_attribute(time_->id(), kUnitAttribute, "s");
    } else {
      check(H5Lcreate_hard(step_->id(), ".", group.get(), kStep, H5P_DEFAULT, H5P_DEFAULT),
            "link " + path_in(name, kStep));
      check(H5Lcreate_hard(time_->id(), ".", group.get(), kTime, H5P_DEFAULT, H5P_DEFAULT),
            "link " + path_in(name, kTime));
    }
    GrowingDataset& value = values_.emplace_back(group.get(), kValue, type, row_shape, rows_);
    if (!unit.empty()) write_attribute(value.id(), kUnitAttribute, unit);
    return value;
  }

  // The element as an earlier run left it in the file.
  GrowingDataset& open(const std::string& name, hid_t type) {
    const h5::Group& group = groups_.emplace_back(
        H5Gopen2(parent_, name.c_str(), H5P_DEFAULT), "open group " + name);
    if (!step_) {
      step_.emplace(group.get(), kStep, H5T_NATIVE_INT64);
      time_.emplace(group.get(), kTime, H5T_NATIVE_DOUBLE);
    }
    return values_.emplace_back(group.get(), kValue, type);
  }

  void append_time(std::int64_t step, double time) {
    step_->append(&step);
    time_->append(&time);
  }

 private:
  hid_t parent_;
  hsize_t rows_ = 0;  // of a new element; an element opened keeps its chunks
  std::deque<h5::Group> groups_;
  std::optional<GrowingDataset> step_, time_;
  std::deque<GrowingDataset> values_;  // a deque: references handed out stay valid
};

struct ScalarSeries {
  const char* name;
  const char* unit;
  double dem::FlowSample::*member;
};
constexpr ScalarSeries kScalarSeries[] = {
    {kKineticEnergyTranslational, "J", &dem::FlowSample::kinetic_translational},
    {kKineticEnergyRotational, "J", &dem::FlowSample::kinetic_rotational},
    {kElasticEnergy, "J", &dem::FlowSample::elastic_energy},
    {kGravityWork, "J", &dem::FlowSample::gravity_work},
    {kMeanAxialVelocity, "m s-1", &dem::FlowSample::mean_axial_velocity},
    {kMassFlux, "kg s-1", &dem::FlowSample::mass_flux},
    {kMassFluxZ0, "kg s-1", &dem::FlowSample::mass_flux_z0},
    {kSeamFlux, "kg s-1", &dem::FlowSample::seam_flux},
};

struct FieldSeries {
  const char* name;
  const char* unit;
  std::vector<double> dem::FlowSample::*member;
};
constexpr FieldSeries kFieldSeries[] = {
    {kPackingFraction, "", &dem::FlowSample::packing_fraction},
    {kAxialVelocity, "m s-1", &dem::FlowSample::axial_velocity},
    {kSlabMassFlux, "kg s-1", &dem::FlowSample::slab_mass_flux},
};

// Paths below are from the file's root group (h5md_format.h), whose groups exist by then.
void write_box(hid_t file, const char* particle_group, double wall_diameter, double length) {
  const h5::Group box = create_group(file, box_group(particle_group));
  write_attribute(box.get(), "dimension", 3);
  write_attribute(box.get(), "boundary", std::vector<std::string>{"none", "none", "periodic"});
  const double edges[3] = {wall_diameter, wall_diameter, length};
  const h5::Dataset dataset =
      write_dataset(file, box_edges(particle_group), H5T_NATIVE_DOUBLE, simple_space({3}), edges);
  write_attribute(dataset.get(), kUnitAttribute, "m");
}

void write_beads(hid_t file, const char* bead_group, const dem::WallGeometry& wall, double length) {
  if (wall.beads.empty()) return;
  create_group(file, bead_group);
  write_box(file, bead_group, wall.diameter, length);
  write_dataset(file, path_in(bead_group, kPosition), wall.beads, "m");
  write_dataset(file, path_in(bead_group, kDiameter), wall.bead_diameter, "m");
}

// The z of the slabs the fields are measured in (dem::measure_flow): `slabs` of equal height over [0, L).
void write_slab_positions(hid_t observables, std::size_t slabs, double length) {
  const double height = length / static_cast<double>(slabs);
  std::vector<double> edges(slabs + 1), centres(slabs);
  for (std::size_t k = 0; k <= slabs; ++k) edges[k] = static_cast<double>(k) * height;
  for (std::size_t k = 0; k < slabs; ++k) centres[k] = (static_cast<double>(k) + 0.5) * height;
  write_dataset(observables, kSlabCentres, centres, "m");
  write_dataset(observables, kSlabEdges, edges, "m");
}

void write_h5md_metadata(hid_t file, const RunDescription& description) {
  const h5::Group h5md = create_group(file, kH5md);
  write_attribute(h5md.get(), kVersionAttribute, H5T_NATIVE_INT, simple_space({2}), kH5mdVersion);
  const h5::Group author = create_group(file, kH5mdAuthor);
  write_attribute(author.get(), "name", description.author);
  if (!description.author_email.empty()) write_attribute(author.get(), "email", description.author_email);
  const h5::Group creator = create_group(file, kH5mdCreator);
  write_attribute(creator.get(), "name", "pipeflow-worker");
  write_attribute(creator.get(), kVersionAttribute, description.code_identity);
  create_group(file, kH5mdModules);
  const h5::Group units = create_group(file, kH5mdUnits);
  const int units_version[2] = {1, 0};
  write_attribute(units.get(), kVersionAttribute, H5T_NATIVE_INT, simple_space({2}), units_version);
  write_attribute(units.get(), "system", "SI");
}

void write_parameters(hid_t file, const RunDescription& description) {
  create_group(file, kParameters);
  write_dataset(file, parameter(kSceneGiven), description.scene_given);
  write_dataset(file, parameter(kScene), description.scene_resolved);
  write_dataset(file, parameter(kSceneJson), description.scene_json);
  write_dataset(file, parameter(kEffects), description.effects);
  write_dataset(file, parameter(kStartupEffects), description.startup_effects);
  create_group(file, kDerived);
  std::set<std::string> contact_types;
  for (const v1::DerivedValue& v : description.derived) {
    if (!v.group().empty() && contact_types.insert(v.group()).second) create_group(file, derived_group(v.group()));
    const std::string name = derived_value(v.name(), v.group());
    if (v.has_number()) {
      write_dataset(file, name, v.number(), v.unit());
    } else if (v.has_count()) {
      const std::int64_t n = v.count();
      write_dataset(file, name, H5T_NATIVE_INT64, scalar_space(), &n);
    } else {
      write_dataset(file, name, v.text());
    }
  }
}

// How many times a run of `steps` steps is observed every `every` steps: at the start, at every
// multiple and at the end (0: at the end only).
hsize_t observations(std::int64_t steps, std::int64_t every) {
  return every > 0 ? static_cast<hsize_t>(steps / every + 2) : 1;
}

}  // namespace

struct H5mdWriter::File {
  h5::File file;
  h5::Group particles, grains, observables;
  ElementGroup snapshots, samples;
  GrowingDataset *position, *velocity, *angular_velocity, *image;
  std::vector<GrowingDataset*> scalar_values, field_values;
  std::size_t slabs;
  std::chrono::steady_clock::time_point last_flush = std::chrono::steady_clock::now();

  // A new file, for a run of sim.derived().total_steps steps, snapshots and samples every so many.
  File(const std::filesystem::path& path, const dem::Simulation& sim, const RunDescription& description,
       std::int64_t snapshot_steps, std::int64_t sample_steps)
      : file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create " + path.string()),
        particles(create_group(file.get(), kParticles)),
        grains(create_group(file.get(), kGrains)),
        observables(create_group(file.get(), kObservables)),
        snapshots(grains.get(), observations(sim.derived().total_steps, snapshot_steps)),
        samples(observables.get(), observations(sim.derived().total_steps, sample_steps)),
        slabs(static_cast<std::size_t>(sim.derived().slabs)) {
    write_attribute(file.get(), kFormatVersionAttribute, kRunFileFormatVersion);
    write_attribute(file.get(), kCodeIdentityAttribute, description.code_identity);
    write_h5md_metadata(file.get(), description);

    const dem::Derived& derived = sim.derived();
    const double length = sim.scene().pipe_length;
    write_box(file.get(), kGrains, derived.wall.diameter, length);
    write_dataset(grains.get(), kMass, derived.particle_mass, "kg");
    write_dataset(grains.get(), kDiameter, sim.scene().particle_diameter, "m");
    const std::vector<hsize_t> per_particle{sim.size(), 3};
    position = &snapshots.add(kPosition, H5T_NATIVE_DOUBLE, per_particle, "m");
    velocity = &snapshots.add(kVelocity, H5T_NATIVE_DOUBLE, per_particle, "m s-1");
    angular_velocity = &snapshots.add(kAngularVelocity, H5T_NATIVE_DOUBLE, per_particle, "s-1");
    image = &snapshots.add(kImage, H5T_NATIVE_INT, per_particle, "");
    write_beads(file.get(), kBeads, derived.wall, length);
    if (derived.startup_steps > 0) write_beads(file.get(), kStartupBeads, derived.startup_wall, length);

    for (const ScalarSeries& series : kScalarSeries)
      scalar_values.push_back(&samples.add(series.name, H5T_NATIVE_DOUBLE, {}, series.unit));
    for (const FieldSeries& series : kFieldSeries)
      field_values.push_back(&samples.add(series.name, H5T_NATIVE_DOUBLE, {slabs}, series.unit));
    write_slab_positions(observables.get(), slabs, length);

    write_parameters(file.get(), description);
  }

  // The file of a run so far, to go on with.
  File(const std::filesystem::path& path, const dem::Simulation& sim)
      : file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "open " + path.string()),
        particles(H5Gopen2(file.get(), kParticles, H5P_DEFAULT), std::string("open group ") + kParticles),
        grains(H5Gopen2(file.get(), kGrains, H5P_DEFAULT), std::string("open group ") + kGrains),
        observables(H5Gopen2(file.get(), kObservables, H5P_DEFAULT), std::string("open group ") + kObservables),
        snapshots(grains.get(), 0),
        samples(observables.get(), 0),
        slabs(static_cast<std::size_t>(sim.derived().slabs)) {
    position = &snapshots.open(kPosition, H5T_NATIVE_DOUBLE);
    velocity = &snapshots.open(kVelocity, H5T_NATIVE_DOUBLE);
    angular_velocity = &snapshots.open(kAngularVelocity, H5T_NATIVE_DOUBLE);
    image = &snapshots.open(kImage, H5T_NATIVE_INT);
    for (const ScalarSeries& series : kScalarSeries)
      scalar_values.push_back(&samples.open(series.name, H5T_NATIVE_DOUBLE));
    for (const FieldSeries& series : kFieldSeries)
      field_values.push_back(&samples.open(series.name, H5T_NATIVE_DOUBLE));
  }
};

H5mdWriter::H5mdWriter(std::filesystem::path path, const dem::Simulation& sim,
                       const RunDescription& description, std::int64_t snapshot_steps, std::int64_t sample_steps)
    : path_(std::move(path)), partial_path_(partial_path_for(path_)), snapshot_steps_(snapshot_steps) {
  // The exceptions name the failed call; HDF5's own error stack on stderr would only bury that message.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = std::make_unique<File>(partial_path_, sim, description, snapshot_steps, sample_steps);
}

H5mdWriter::H5mdWriter(std::filesystem::path path, const dem::Simulation& sim, std::int64_t snapshot_steps,
                       const State& resumed)
    : path_(std::move(path)), partial_path_(partial_path_for(path_)), snapshot_steps_(snapshot_steps),
      last_snapshot_step_(resumed.last_snapshot_step) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = std::make_unique<File>(partial_path_, sim);
}

H5mdWriter::~H5mdWriter() = default;

bool H5mdWriter::observe(const dem::Simulation& sim) {
  write_snapshot(sim);
  return true;
}

void H5mdWriter::finish(const dem::Simulation& sim) {
  if (sim.step() != last_snapshot_step_) write_snapshot(sim);
}

void H5mdWriter::write_snapshot(const dem::Simulation& sim) {
  File& f = *file_;
  f.snapshots.append_time(sim.step(), sim.time());
  f.position->append(sim.positions().data());
  f.velocity->append(sim.velocities().data());
  f.angular_velocity->append(sim.angular_velocities().data());
  std::vector<int> images(3 * sim.size(), 0);  // only z is periodic
  for (std::size_t i = 0; i < sim.size(); ++i) images[3 * i + 2] = sim.images()[i];
  f.image->append(images.data());
  last_snapshot_step_ = sim.step();
  flush_now_and_then();
}

bool H5mdWriter::on_sample(const dem::FlowSample& sample) {
  File& f = *file_;
  f.samples.append_time(sample.step, sample.time);
  for (std::size_t k = 0; k < std::size(kScalarSeries); ++k)
    f.scalar_values[k]->append(&(sample.*kScalarSeries[k].member));
  for (std::size_t k = 0; k < std::size(kFieldSeries); ++k) {
    const std::vector<double>& field = sample.*kFieldSeries[k].member;
    if (field.size() != f.slabs)
      throw h5::Error(std::string("a sample of ") + kFieldSeries[k].name + " has " +
                      std::to_string(field.size()) + " slabs, the file " + std::to_string(f.slabs));
    f.field_values[k]->append(field.data());
  }
  flush_now_and_then();
  return true;
}

void H5mdWriter::flush_now_and_then() {
  if (std::chrono::steady_clock::now() - file_->last_flush >= kFlushEvery) flush();
}

void H5mdWriter::flush() {
  check(H5Fflush(file_->file.get(), H5F_SCOPE_GLOBAL), "flush " + partial_path_.string());
  file_->last_flush = std::chrono::steady_clock::now();
}

void H5mdWriter::commit() {
  flush();
  file_.reset();
  std::filesystem::rename(partial_path_, path_);
}

}  // namespace pipeflow::runfile
