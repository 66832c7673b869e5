#include "scene/scene_preparation.h"

#include <cmath>
#include <stdexcept>

#include "dem/errors.h"
#include "scene/scene_defaults.h"
#include "scene/scene_validation.h"

namespace pipeflow::scene {

namespace {
Eigen::Vector3d vector(const v1::Vec3& v) { return {v.x(), v.y(), v.z()}; }

dem::TextureKind texture_kind(v1::Texture::KindCase kind) {
  switch (kind) {
    case v1::Texture::kHelix: return dem::TextureKind::helix;
    case v1::Texture::kRings: return dem::TextureKind::rings;
    case v1::Texture::kRandom: return dem::TextureKind::random;
    case v1::Texture::kLine: return dem::TextureKind::line;
    case v1::Texture::KIND_NOT_SET: break;
  }
  return dem::TextureKind::none;
}

dem::TextureSpec texture_spec(const v1::Texture& texture) {
  dem::TextureSpec spec;
  const v1::BeadTexture* beads = selected_beads(texture);
  if (beads == nullptr) return spec;
  spec.kind = texture_kind(texture.kind_case());
  spec.wavelength = beads->wavelength();
  spec.beads_per_wavelength = static_cast<int>(beads->beads_per_wavelength());
  spec.bead_diameter_ratio = beads->bead_diameter_ratio();
  spec.start_angle = beads->start_angle();
  return spec;
}

dem::Material material(const v1::Material& m, double density) {
  dem::Material spec;
  spec.density = density;
  spec.young_modulus = m.young_modulus();
  spec.poisson_ratio = m.poisson_ratio();
  spec.friction = m.friction();
  spec.restitution = m.restitution();
  spec.restitution_speed = m.restitution_speed();
  spec.normal_damping = m.normal_damping() == v1::CONSTANT_RESTITUTION
                            ? dem::NormalDamping::constant_restitution
                            : dem::NormalDamping::viscoelastic;
  spec.friction_cap = m.friction_cap() == v1::SPRING ? dem::FrictionCap::spring : dem::FrictionCap::total;
  spec.bead_damping = m.bead_damping() == v1::PARTICLE_VALUES ? dem::BeadDamping::particle_values
                                                              : dem::BeadDamping::same_restitution;
  spec.normal_force_clip = m.normal_force_clip();
  return spec;
}

// What the core refuses is a bad scene too; its message names the quantity, the value and the limit.
dem::Derived derive_checked(const dem::SceneSpec& spec) {
  try {
    return dem::derive(spec);
  } catch (const dem::ConfigError& e) {
    throw SceneError("scene", e.what());
  } catch (const std::invalid_argument& e) {
    throw SceneError("scene", e.what());
  }
}
}  // namespace

double nominal_pipe_diameter(const v1::Scene& s) {
  return s.pipe().has_diameter() ? s.pipe().diameter() : s.pipe().diameter_ratio() * s.particles().diameter();
}

double pipe_volume_in_particles(double pipe_diameter, double pipe_length, double particle_diameter) {
  const double pipe_volume = pipe_diameter * pipe_diameter * pipe_length / 4;  // both volumes over pi
  const double particle_volume = particle_diameter * particle_diameter * particle_diameter / 6;
  return pipe_volume / particle_volume;
}

std::size_t particles_for_fill_fraction(double fill_fraction, double pipe_diameter, double pipe_length,
                                        double particle_diameter) {
  return static_cast<std::size_t>(
      std::llround(fill_fraction * pipe_volume_in_particles(pipe_diameter, pipe_length, particle_diameter)));
}

dem::SceneSpec to_spec(const v1::Scene& s) {
  dem::SceneSpec spec;
  spec.seed = s.seed();
  const v1::Particles& p = s.particles();
  spec.particle_diameter = p.diameter();
  spec.material = material(s.material(), p.density());
  spec.pipe_diameter = nominal_pipe_diameter(s);
  spec.pipe_length = s.pipe().length();
  if (p.has_fill_fraction())
    spec.count =
        particles_for_fill_fraction(p.fill_fraction(), spec.pipe_diameter, spec.pipe_length, p.diameter());
  else if (p.has_count())
    spec.count = p.count();
  spec.radial_speed = p.radial_speed();
  for (const v1::Body& body : p.bodies())
    spec.bodies.push_back(
        {vector(body.position()), vector(body.velocity()), vector(body.angular_velocity())});
  spec.texture = texture_spec(s.texture());

  const v1::Run& run = s.run();
  spec.duration = run.duration();
  if (run.has_timestep()) spec.timestep = run.timestep();
  if (run.has_timestep_fraction()) spec.timestep_fraction = run.timestep_fraction();
  spec.gravity = run.gravity();
  if (run.has_startup()) {
    spec.startup_duration = run.startup().duration();
    spec.startup_texture = texture_spec(run.startup().texture());
  }
  spec.neighbor_skin = run.neighbor_skin();
  spec.max_overlap = run.max_overlap();

  const v1::Measure& m = s.measure();
  spec.sample_interval = m.sample_interval();
  spec.slabs = static_cast<int>(m.slabs());  // 0 (unset): the core's default
  spec.snapshot_interval = m.snapshot_interval();
  if (m.has_settle_time()) spec.settle_time = m.settle_time();
  spec.jam = {m.jam().speed(), m.jam().duration(), !m.jam().continue_after_jam()};
  return spec;
}

namespace {
// Validates `resolved` (given: as the user wrote it, for the checks that need it) and derives the core's
// values once; a scene that the core refuses for its timestep is derived again at the default timestep
// to say so under run.timestep. Fills the defaults that follow from the core where they are unset.
PreparedScene prepare(const v1::Scene& given, v1::Scene resolved) {
  PreparedScene prepared{given, std::move(resolved), {}, {}};
  v1::Scene& r = prepared.resolved;
  if (auto problems = find_problems(given, r); !problems.empty()) throw SceneError(std::move(problems));
  prepared.spec = to_spec(r);
  try {
    prepared.derived = derive_checked(prepared.spec);
  } catch (const SceneError&) {
    if (!prepared.spec.timestep) throw;
    dem::SceneSpec at_default_timestep = prepared.spec;
    at_default_timestep.timestep.reset();
    const dem::Derived derived = derive_checked(at_default_timestep);
    if (auto problems = find_derived_problems(r, derived, *prepared.spec.timestep); !problems.empty())
      throw SceneError(std::move(problems));
    throw;
  }
  if (auto problems = find_derived_problems(r, prepared.derived, prepared.derived.timestep); !problems.empty())
    throw SceneError(std::move(problems));

  v1::Run& run = *r.mutable_run();
  if (!run.has_timestep()) run.set_timestep(prepared.derived.timestep);
  run.clear_timestep_fraction();
  v1::Measure& measure = *r.mutable_measure();
  if (!measure.has_slabs()) measure.set_slabs(static_cast<std::uint32_t>(prepared.derived.slabs));
  if (!measure.has_settle_time()) measure.set_settle_time(prepared.derived.settle_time);
  return prepared;
}
}  // namespace

PreparedScene prepare_scene(const v1::Scene& given) { return prepare(given, with_defaults(given)); }

PreparedScene prepare_resolved(const v1::Scene& given, const v1::Scene& resolved) { return prepare(given, resolved); }

}  // namespace pipeflow::scene
