#include "runfile/checkpoint.h"

#include <algorithm>

#include "pipeflow/v1/run_state.pb.h"
#include "runfile/h5_handle.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"

namespace pipeflow::runfile {
namespace {
using Eigen::Vector3d;
using google::protobuf::RepeatedField;

void put(RepeatedField<double>& out, const std::vector<Vector3d>& vectors) {
  out.Reserve(static_cast<int>(3 * vectors.size()));
  for (const Vector3d& v : vectors) out.Add(v.data(), v.data() + 3);
}
void put(RepeatedField<double>& out, const Vector3d& v) { out.Add(v.data(), v.data() + 3); }

// Reads [3n] doubles; a wrong count is a damaged checkpoint.
std::vector<Vector3d> vectors(const RepeatedField<double>& in, std::size_t n, const char* what) {
  if (static_cast<std::size_t>(in.size()) != 3 * n)
    throw CheckpointError(std::string("the checkpoint's ") + what + " has " + std::to_string(in.size()) +
                          " values, not " + std::to_string(3 * n));
  std::vector<Vector3d> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Vector3d(in[3 * i], in[3 * i + 1], in[3 * i + 2]);
  return out;
}

void put(v1::ContactLists& out, const std::vector<int>& offsets, const std::vector<dem::NeighborList::Entry>& entries) {
  out.mutable_offsets()->Add(offsets.begin(), offsets.end());
  for (const dem::NeighborList::Entry& e : entries) {
    out.add_partner(e.j);
    out.add_touching(e.touching);
    put(*out.mutable_shear(), e.shear);
  }
}

std::vector<dem::NeighborList::Entry> entries(const v1::ContactLists& in, const char* what) {
  const std::size_t n = static_cast<std::size_t>(in.partner_size());
  if (static_cast<std::size_t>(in.touching_size()) != n)
    throw CheckpointError(std::string("the checkpoint's ") + what + " lists are damaged");
  const std::vector<Vector3d> shear = vectors(in.shear(), n, what);
  std::vector<dem::NeighborList::Entry> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = {in.partner(static_cast<int>(k)), in.touching(static_cast<int>(k)), shear[k]};
  return out;
}

v1::RunState to_proto(const RunCheckpoint& c) {
  v1::RunState p;
  const dem::SavedState& s = c.simulation;
  p.set_step(s.step);
  p.set_final_wall(s.final_wall);
  p.set_half_step(s.half_step);
  put(*p.mutable_position(), s.x);
  put(*p.mutable_velocity(), s.v);
  put(*p.mutable_angular_velocity(), s.w);
  put(*p.mutable_force(), s.f);
  put(*p.mutable_torque(), s.t);
  p.mutable_image()->Add(s.image.begin(), s.image.end());
  p.mutable_body_id()->Add(s.id.begin(), s.id.end());
  put(*p.mutable_pairs(), s.neighbors.offsets, s.neighbors.entries);
  put(*p.mutable_list_reference(), s.neighbors.reference);
  put(*p.mutable_list_drift(), s.neighbors.drift);
  put(*p.mutable_list_drift_step(), s.neighbors.drift_step);
  p.set_list_builds(s.neighbors.builds);
  std::vector<int> bead_offsets{0};
  std::vector<dem::NeighborList::Entry> bead_entries;
  for (const dem::WallContact& wall : s.wall_contacts) {
    p.add_wall_touching(wall.touching);
    put(*p.mutable_wall_shear(), wall.shear);
  }
  for (const dem::BeadList& list : s.bead_lists) {
    p.add_bead_list_valid(list.valid);
    p.add_bead_list_touching(list.touching);
    put(*p.mutable_bead_list_reference(), list.reference);
    bead_entries.insert(bead_entries.end(), list.entries.begin(), list.entries.end());
    bead_offsets.push_back(static_cast<int>(bead_entries.size()));
  }
  put(*p.mutable_bead_contacts(), bead_offsets, bead_entries);
  p.set_gravity_displacement(s.gravity_displacement);
  p.set_max_overlap(s.max_xi);
  p.set_max_overlap_body(s.max_xi_body);

  p.mutable_sampler_last_images()->Add(c.sampler.last_images.begin(), c.sampler.last_images.end());
  p.set_sampler_last_time(c.sampler.last_time);
  if (c.energy_guard.min_balance) p.set_energy_min_balance(*c.energy_guard.min_balance);
  p.set_energy_scale(c.energy_guard.energy_scale);
  p.set_statistics_count(c.statistics.count);
  p.set_statistics_sum_v(c.statistics.sum_v);
  p.set_statistics_sum_q(c.statistics.sum_q);
  p.set_statistics_mean_q0(c.statistics.mean_q0);
  p.set_statistics_m2_q0(c.statistics.m2_q0);
  if (c.statistics.quiet_since) p.set_below_jam_speed_since(*c.statistics.quiet_since);
  if (c.statistics.jam_time) p.set_jam_time(*c.statistics.jam_time);
  p.set_last_snapshot_step(c.writer.last_snapshot_step);
  p.set_samples(c.samples);
  p.set_wall_time(c.wall_time);
  p.set_wall_time_outside_core(c.wall_time_outside_core);
  return p;
}

RunCheckpoint from_proto(const v1::RunState& p) {
  RunCheckpoint c;
  dem::SavedState& s = c.simulation;
  const std::size_t n = static_cast<std::size_t>(p.image_size());
  s.step = p.step();
  s.final_wall = p.final_wall();
  s.half_step = p.half_step();
  s.x = vectors(p.position(), n, "positions");
  s.v = vectors(p.velocity(), n, "velocities");
  s.w = vectors(p.angular_velocity(), n, "angular velocities");
  s.f = vectors(p.force(), n, "forces");
  s.t = vectors(p.torque(), n, "torques");
  s.image.assign(p.image().begin(), p.image().end());
  s.id.assign(p.body_id().begin(), p.body_id().end());
  s.neighbors.offsets.assign(p.pairs().offsets().begin(), p.pairs().offsets().end());
  s.neighbors.entries = entries(p.pairs(), "neighbour");
  s.neighbors.reference = vectors(p.list_reference(), n, "neighbour-list reference");
  s.neighbors.drift = vectors(p.list_drift(), 1, "neighbour-list drift")[0];
  s.neighbors.drift_step = vectors(p.list_drift_step(), 1, "neighbour-list drift step")[0];
  s.neighbors.builds = p.list_builds();
  const std::vector<Vector3d> wall_shear = vectors(p.wall_shear(), n, "wall shear");
  const std::vector<Vector3d> bead_reference = vectors(p.bead_list_reference(), n, "bead-list reference");
  const std::vector<dem::NeighborList::Entry> bead_entries = entries(p.bead_contacts(), "bead");
  const auto& bead_offsets = p.bead_contacts().offsets();
  if (static_cast<std::size_t>(p.wall_touching_size()) != n || static_cast<std::size_t>(p.bead_list_valid_size()) != n ||
      static_cast<std::size_t>(p.bead_list_touching_size()) != n ||
      static_cast<std::size_t>(bead_offsets.size()) != n + 1 || bead_offsets[0] != 0 ||
      bead_offsets[static_cast<int>(n)] != static_cast<int>(bead_entries.size()) ||
      !std::is_sorted(bead_offsets.begin(), bead_offsets.end()))
    throw CheckpointError("the checkpoint's wall and bead contacts are damaged");
  for (std::size_t i = 0; i < n; ++i) {
    const int k = static_cast<int>(i);
    s.wall_contacts.push_back({p.wall_touching(k), wall_shear[i]});
    dem::BeadList& list = s.bead_lists.emplace_back();
    list.valid = p.bead_list_valid(k);
    list.touching = p.bead_list_touching(k);
    list.reference = bead_reference[i];
    list.entries.assign(bead_entries.begin() + bead_offsets[k], bead_entries.begin() + bead_offsets[k + 1]);
  }
  s.gravity_displacement = p.gravity_displacement();
  s.max_xi = p.max_overlap();
  s.max_xi_body = static_cast<long>(p.max_overlap_body());

  c.sampler.last_images.assign(p.sampler_last_images().begin(), p.sampler_last_images().end());
  c.sampler.last_time = p.sampler_last_time();
  if (p.has_energy_min_balance()) c.energy_guard.min_balance = p.energy_min_balance();
  c.energy_guard.energy_scale = p.energy_scale();
  c.statistics.count = p.statistics_count();
  c.statistics.sum_v = p.statistics_sum_v();
  c.statistics.sum_q = p.statistics_sum_q();
  c.statistics.mean_q0 = p.statistics_mean_q0();
  c.statistics.m2_q0 = p.statistics_m2_q0();
  if (p.has_below_jam_speed_since()) c.statistics.quiet_since = p.below_jam_speed_since();
  if (p.has_jam_time()) c.statistics.jam_time = p.jam_time();
  c.writer.last_snapshot_step = p.last_snapshot_step();
  c.samples = p.samples();
  c.wall_time = p.wall_time();
  c.wall_time_outside_core = p.wall_time_outside_core();
  return c;
}

h5::Dataspace scalar_space() { return {H5Screate(H5S_SCALAR), "create a scalar dataspace"}; }

template <class T>
void write_scalar_attribute(hid_t object, const char* name, hid_t type, const T& value) {
  h5::Attribute attribute(H5Acreate2(object, name, type, scalar_space().get(), H5P_DEFAULT, H5P_DEFAULT),
                          std::string("create attribute ") + name);
  h5::check(H5Awrite(attribute.get(), type, &value), std::string("write attribute ") + name);
}

template <class T>
T read_scalar_attribute(hid_t object, const char* name, hid_t type) {
  h5::Attribute attribute(H5Aopen(object, name, H5P_DEFAULT), std::string("open attribute ") + name);
  T value{};
  h5::check(H5Aread(attribute.get(), type, &value), std::string("read attribute ") + name);
  return value;
}

void write_text_attribute(hid_t object, const char* name, const std::string& text) {
  h5::Datatype type(H5Tcopy(H5T_C_S1), "copy the string type");
  h5::check(H5Tset_size(type.get(), std::max<std::size_t>(1, text.size())), "set a string length");
  h5::check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "set string padding");
  h5::Attribute attribute(H5Acreate2(object, name, type.get(), scalar_space().get(), H5P_DEFAULT, H5P_DEFAULT),
                          std::string("create attribute ") + name);
  std::string padded = text;
  padded.resize(std::max<std::size_t>(1, text.size()), '\0');
  h5::check(H5Awrite(attribute.get(), type.get(), padded.data()), std::string("write attribute ") + name);
}

std::string read_text_attribute(hid_t object, const char* name) {
  h5::Attribute attribute(H5Aopen(object, name, H5P_DEFAULT), std::string("open attribute ") + name);
  h5::Datatype type(H5Aget_type(attribute.get()), std::string("get the type of attribute ") + name);
  std::string text(H5Tget_size(type.get()), '\0');
  h5::check(H5Aread(attribute.get(), type.get(), text.data()), std::string("read attribute ") + name);
  text.resize(std::min(text.size(), text.find('\0')));
  return text;
}

// The checkpoint group of a file opened for it; CheckpointError when there is none of a known version.
h5::Group open_checkpoint_group(hid_t file, const std::filesystem::path& path) {
  if (H5Lexists(file, kCheckpoint, H5P_DEFAULT) <= 0)
    throw CheckpointError(path.string() + " is a run file but not a checkpoint: it has no state");
  h5::Group group(H5Gopen2(file, kCheckpoint, H5P_DEFAULT), std::string("open group ") + kCheckpoint);
  const int version = read_scalar_attribute<int>(group.get(), kVersionAttribute, H5T_NATIVE_INT);
  if (version != kCheckpointFormatVersion)
    throw CheckpointError(path.string() + " is a checkpoint of format version " + std::to_string(version) +
                          "; this pipeflow reads version " + std::to_string(kCheckpointFormatVersion));
  return group;
}

h5::File open_file(const std::filesystem::path& path, unsigned flags) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw CheckpointError(path.string() + " is not a checkpoint (not an HDF5 file)");
  return {H5Fopen(path.c_str(), flags, H5P_DEFAULT), "open " + path.string()};
}

}  // namespace

std::uintmax_t write_checkpoint(const std::filesystem::path& checkpoint, const std::filesystem::path& run_file,
                                const RunCheckpoint& state, const std::string& code, double time) {
  const std::filesystem::path partial = checkpoint.string() + ".partial";
  std::filesystem::copy_file(run_file, partial, std::filesystem::copy_options::overwrite_existing);
  {
    const h5::File file = open_file(partial, H5F_ACC_RDWR);
    const h5::Group group(H5Gcreate2(file.get(), kCheckpoint, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                          std::string("create group ") + kCheckpoint);
    write_scalar_attribute(group.get(), kVersionAttribute, H5T_NATIVE_INT, kCheckpointFormatVersion);
    write_text_attribute(group.get(), kCheckpointCode, code);
    write_scalar_attribute(group.get(), kCheckpointStep, H5T_NATIVE_INT64, state.simulation.step);
    write_scalar_attribute(group.get(), kCheckpointTime, H5T_NATIVE_DOUBLE, time);
    const std::string bytes = to_proto(state).SerializeAsString();
    const hsize_t size = bytes.size();
    const h5::Dataspace space(H5Screate_simple(1, &size, nullptr), "create a dataspace");
    const h5::Dataset dataset(H5Dcreate2(file.get(), kCheckpointState, H5T_NATIVE_UINT8, space.get(), H5P_DEFAULT,
                                         H5P_DEFAULT, H5P_DEFAULT),
                              std::string("create dataset ") + kCheckpointState);
    h5::check(H5Dwrite(dataset.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()),
              std::string("write dataset ") + kCheckpointState);
  }
  std::filesystem::rename(partial, checkpoint);
  return std::filesystem::file_size(checkpoint);
}

// A checkpoint that HDF5 cannot read is a damaged checkpoint, said with its name.
template <class Read>
auto reading(const std::filesystem::path& checkpoint, Read read) {
  try {
    return read();
  } catch (const h5::Error& e) {
    throw CheckpointError(checkpoint.string() + " is damaged: " + e.what());
  } catch (const RunFileError& e) {
    throw CheckpointError(checkpoint.string() + ": " + e.what());
  }
}

CheckpointInfo read_checkpoint_info(const std::filesystem::path& checkpoint) {
  return reading(checkpoint, [&] {
  CheckpointInfo info;
  {
    const h5::File file = open_file(checkpoint, H5F_ACC_RDONLY);
    const h5::Group group = open_checkpoint_group(file.get(), checkpoint);
    info.code = read_text_attribute(group.get(), kCheckpointCode);
    info.step = read_scalar_attribute<std::int64_t>(group.get(), kCheckpointStep, H5T_NATIVE_INT64);
    info.time = read_scalar_attribute<double>(group.get(), kCheckpointTime, H5T_NATIVE_DOUBLE);
  }
  const RunFile run(checkpoint);
  info.scene_given = run.read_strings(parameter(kSceneGiven)).at(0);
  info.scene_resolved = run.read_strings(parameter(kScene)).at(0);
  return info;
  });
}

RunCheckpoint resume_from(const std::filesystem::path& checkpoint, const std::filesystem::path& run_file) {
  std::filesystem::copy_file(checkpoint, run_file, std::filesystem::copy_options::overwrite_existing);
  return reading(checkpoint, [&] {
  const h5::File file = open_file(run_file, H5F_ACC_RDWR);
  std::string bytes;
  {
    const h5::Group group = open_checkpoint_group(file.get(), checkpoint);
    const h5::Dataset dataset(H5Dopen2(file.get(), kCheckpointState, H5P_DEFAULT),
                              std::string("open dataset ") + kCheckpointState);
    const h5::Dataspace space(H5Dget_space(dataset.get()), "get the dataspace of the state");
    bytes.resize(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
    h5::check(H5Dread(dataset.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data()),
              std::string("read dataset ") + kCheckpointState);
  }
  v1::RunState state;
  if (!state.ParseFromString(bytes)) throw CheckpointError(checkpoint.string() + ": the state does not load");
  // The run file goes on without the state; the space it took stays unused inside the file.
  h5::check(H5Ldelete(file.get(), kCheckpoint, H5P_DEFAULT), "remove the state from " + run_file.string());
  return from_proto(state);
  });
}

}  // namespace pipeflow::runfile
