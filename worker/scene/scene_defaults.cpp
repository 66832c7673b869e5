#include "scene/scene_defaults.h"

#include <utility>

#include "dem/scene_spec.h"

namespace pipeflow::scene {

namespace {
// The core's own defaults are the paper's Table 1; taking them from there keeps one copy.
const dem::SceneSpec kCore;
const dem::TextureSpec kCoreTexture;

void fill(v1::BeadTexture& beads) {
  if (!beads.has_beads_per_wavelength()) beads.set_beads_per_wavelength(kCoreTexture.beads_per_wavelength);
  if (!beads.has_bead_diameter_ratio()) beads.set_bead_diameter_ratio(kCoreTexture.bead_diameter_ratio);
  if (!beads.has_start_angle()) beads.set_start_angle(kCoreTexture.start_angle);
}

void fill(v1::Material& m) {
  const dem::Material& core = kCore.material;
  if (!m.has_young_modulus()) m.set_young_modulus(core.young_modulus);
  if (!m.has_poisson_ratio()) m.set_poisson_ratio(core.poisson_ratio);
  if (!m.has_friction()) m.set_friction(core.friction);
  if (!m.has_restitution()) m.set_restitution(core.restitution);
  if (!m.has_restitution_speed()) m.set_restitution_speed(core.restitution_speed);
  if (m.normal_damping() == v1::NORMAL_DAMPING_UNSPECIFIED) m.set_normal_damping(v1::VISCOELASTIC);
  if (m.friction_cap() == v1::FRICTION_CAP_UNSPECIFIED) m.set_friction_cap(v1::TOTAL);
  if (m.bead_damping() == v1::BEAD_DAMPING_UNSPECIFIED) m.set_bead_damping(v1::SAME_RESTITUTION);
  if (!m.has_normal_force_clip()) m.set_normal_force_clip(core.normal_force_clip);
}
}  // namespace

const v1::BeadTexture* selected_beads(const v1::Texture& texture) {
  switch (texture.kind_case()) {
    case v1::Texture::kHelix: return &texture.helix();
    case v1::Texture::kRings: return &texture.rings();
    case v1::Texture::kRandom: return &texture.random();
    case v1::Texture::kLine: return &texture.line();
    case v1::Texture::KIND_NOT_SET: return nullptr;
  }
  return nullptr;
}

v1::BeadTexture* selected_beads(v1::Texture& texture) {
  return const_cast<v1::BeadTexture*>(selected_beads(std::as_const(texture)));
}

v1::Scene with_defaults(const v1::Scene& given) {
  v1::Scene scene = given;
  if (!scene.has_seed()) scene.set_seed(kCore.seed);

  v1::Particles& particles = *scene.mutable_particles();
  if (!particles.has_diameter()) particles.set_diameter(kCore.particle_diameter);
  if (!particles.has_density()) particles.set_density(kCore.material.density);
  if (!particles.has_radial_speed() && particles.bodies().empty())
    particles.set_radial_speed(kCore.radial_speed);

  fill(*scene.mutable_material());

  v1::Pipe& pipe = *scene.mutable_pipe();
  if (!pipe.has_diameter() && !pipe.has_diameter_ratio()) pipe.set_diameter_ratio(kDefaultDiameterRatio);
  if (!pipe.has_length()) pipe.set_length(kCore.pipe_length);

  if (v1::BeadTexture* beads = selected_beads(*scene.mutable_texture())) fill(*beads);

  v1::Run& run = *scene.mutable_run();
  if (!run.has_gravity()) run.set_gravity(kCore.gravity);
  if (!run.has_neighbor_skin()) run.set_neighbor_skin(kCore.neighbor_skin);
  if (!run.has_max_overlap()) run.set_max_overlap(kCore.max_overlap);
  if (run.has_startup())
    if (v1::BeadTexture* beads = selected_beads(*run.mutable_startup()->mutable_texture())) fill(*beads);

  v1::Measure& measure = *scene.mutable_measure();
  if (!measure.has_sample_interval()) measure.set_sample_interval(kCore.sample_interval);
  if (!measure.has_snapshot_interval()) measure.set_snapshot_interval(kCore.snapshot_interval);
  v1::JamCriterion& jam = *measure.mutable_jam();
  if (!jam.has_speed()) jam.set_speed(kCore.jam.speed);
  if (!jam.has_duration()) jam.set_duration(kCore.jam.duration);
  return scene;
}

}  // namespace pipeflow::scene
