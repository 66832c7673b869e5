#pragma once
// The layout of a pipeflow run file, shared by its writer and every reader (worker, server, client):
// the version marks and the name of every group and dataset, each spelled here once.
//
//   /                        attributes pipeflow_format_version, pipeflow_code_identity
//   h5md/                    version [1,1], author/{name, email (when given)}, creator/{name,version
//                            (the code identity)}, modules/units (system SI)
//   particles/grains/        box (dimension 3, boundary none/none/periodic, edges [D', D', L]),
//                            position, velocity, angular_velocity, image: {step, time, value[T,N,3]},
//                            mass, diameter
//   particles/beads/         box, position [N_b,3], diameter (when the run has a texture)
//   particles/startup_beads/ the same for the startup texture
//   observables/             kinetic_energy_translational, kinetic_energy_rotational, elastic_energy,
//                            gravity_work, mean_axial_velocity, mass_flux, mass_flux_z0, seam_flux:
//                            {step, time, value[T]}; packing_fraction, axial_velocity, slab_mass_flux:
//                            {step, time, value[T,slabs]}; slab_centres [slabs] and slab_edges
//                            [slabs+1], the z of the slabs those fields are of
//   parameters/              scene_given, scene (text format), scene_json (scene in protobuf's JSON
//                            mapping), effects, startup_effects,
//                            derived/<name> and derived/<contact type>/<name> (scalars, attribute unit)
//   checkpoint/              only in a checkpoint (checkpoint.h): attributes version, code, step,
//                            time; state, the bytes of a pipeflow.v1.RunState (proto/.../run_state.proto)
//
// Paths are relative to the root group. Every dataset with a physical dimension carries the attribute
// unit in H5MD's syntax ("m s-1", "kg m+2"); the dimensionless have none.
#include <string>
#include <string_view>

namespace pipeflow::runfile {

// The H5MD specification the layout follows (h5md/version).
inline constexpr int kH5mdVersion[2] = {1, 1};
// pipeflow's own layout on top of H5MD (attribute kFormatVersionAttribute of the root group). Raise it
// whenever a reader of the old layout would misread the new one.
inline constexpr int kRunFileFormatVersion = 1;
inline constexpr const char* kFormatVersionAttribute = "pipeflow_format_version";
// The code identity of the pipeflow-worker that wrote the file (README "Results that know their
// code"), an attribute of the root group and h5md/creator/version: which code the stored result is of.
inline constexpr const char* kCodeIdentityAttribute = "pipeflow_code_identity";

// A path below a group.
inline std::string path_in(std::string_view group, std::string_view name) {
  return std::string(group) + "/" + std::string(name);
}

// H5MD's metadata.
inline constexpr const char* kH5md = "h5md";
inline constexpr const char* kVersionAttribute = "version";  // of h5md and of each module
inline constexpr const char* kH5mdAuthor = "h5md/author";  // attributes name and, when given, email
inline constexpr const char* kH5mdCreator = "h5md/creator";
inline constexpr const char* kH5mdModules = "h5md/modules";
inline constexpr const char* kH5mdUnits = "h5md/modules/units";
// The attribute of every dataset with a unit: SI, in H5MD's unit strings, unit symbols separated by
// spaces, each with its power as a signed integer ("kg m+2", "m s-1"). Two derived values have rational
// powers, which H5MD's integers cannot say; they are written the same way ("N m-3/2").
inline constexpr const char* kUnitAttribute = "unit";

// An H5MD time-dependent element: a group of the datasets step, time and value (one row per time).
inline constexpr const char* kStep = "step";
inline constexpr const char* kTime = "time";
inline constexpr const char* kValue = "value";
struct TimeSeries {
  std::string group;
  std::string step() const { return path_in(group, kStep); }
  std::string time() const { return path_in(group, kTime); }
  std::string value() const { return path_in(group, kValue); }
};

// The particle groups: the grains, and the beads of the texture (after and during the startup).
inline constexpr const char* kParticles = "particles";
inline constexpr const char* kGrains = "particles/grains";
inline constexpr const char* kBeads = "particles/beads";
inline constexpr const char* kStartupBeads = "particles/startup_beads";
// In each particle group: its H5MD box, whose edges are [D', D', L].
inline std::string box_group(std::string_view particle_group) { return path_in(particle_group, "box"); }
inline std::string box_edges(std::string_view particle_group) { return path_in(box_group(particle_group), "edges"); }
// The grains' snapshots, time series of [N,3] (particles/grains/NAME), and the beads' fixed [N_b,3]
// positions (particles/beads/position).
inline constexpr const char* kPosition = "position";
inline constexpr const char* kVelocity = "velocity";
inline constexpr const char* kAngularVelocity = "angular_velocity";
inline constexpr const char* kImage = "image";  // net crossings of z = 0: unwrapped z = z + image L
inline TimeSeries snapshot(std::string_view name) { return {path_in(kGrains, name)}; }
// Scalars of every grain, and every bead's diameter.
inline constexpr const char* kMass = "mass";
inline constexpr const char* kDiameter = "diameter";

// The flow samples, one per measure.sample_interval (observables/NAME).
inline constexpr const char* kObservables = "observables";
inline TimeSeries observable(std::string_view name) { return {path_in(kObservables, name)}; }
// Scalars, value[T].
inline constexpr const char* kKineticEnergyTranslational = "kinetic_energy_translational";
inline constexpr const char* kKineticEnergyRotational = "kinetic_energy_rotational";
inline constexpr const char* kElasticEnergy = "elastic_energy";
inline constexpr const char* kGravityWork = "gravity_work";
inline constexpr const char* kMeanAxialVelocity = "mean_axial_velocity";
inline constexpr const char* kMassFlux = "mass_flux";
inline constexpr const char* kMassFluxZ0 = "mass_flux_z0";
inline constexpr const char* kSeamFlux = "seam_flux";
// The t x z fields, value[T, slabs] from z = 0 up: phi(t, z), <-v_z>(t, z) and mdot(t, z).
inline constexpr const char* kPackingFraction = "packing_fraction";
inline constexpr const char* kAxialVelocity = "axial_velocity";
inline constexpr const char* kSlabMassFlux = "slab_mass_flux";
// The z axis of those fields, time-independent: each slab's centre, and the slabs' edges from z = 0 to L.
inline constexpr const char* kSlabCentres = "slab_centres";
inline constexpr const char* kSlabEdges = "slab_edges";

// What the run was asked and what it derived (parameters/NAME).
inline constexpr const char* kParameters = "parameters";
inline constexpr const char* kSceneGiven = "scene_given";  // text format, as read (after --set)
inline constexpr const char* kScene = "scene";             // text format, every default applied
inline constexpr const char* kSceneJson = "scene_json";    // the same scene, protobuf's JSON mapping
inline constexpr const char* kEffects = "effects";
inline constexpr const char* kStartupEffects = "startup_effects";
inline std::string parameter(std::string_view name) { return path_in(kParameters, name); }
// The derived values (scene::derived_values names them), in groups by contact type where they have one.
inline constexpr const char* kDerived = "parameters/derived";
inline std::string derived_group(std::string_view contact_type) { return path_in(kDerived, contact_type); }
inline std::string derived_value(std::string_view name, std::string_view contact_type = {}) {
  return path_in(contact_type.empty() ? std::string(kDerived) : derived_group(contact_type), name);
}

// A checkpoint's state, in a copy of the run file so far. Raise the version whenever a reader of the
// old state would misread the new one.
inline constexpr const char* kCheckpoint = "checkpoint";
inline constexpr int kCheckpointFormatVersion = 1;
inline constexpr const char* kCheckpointState = "checkpoint/state";
inline constexpr const char* kCheckpointCode = "code";
inline constexpr const char* kCheckpointStep = "step";
inline constexpr const char* kCheckpointTime = "time";

}  // namespace pipeflow::runfile
