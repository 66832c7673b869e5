#include "state_scene.h"

#include <cstdio>

#include "common/text_file.h"
#include "scene/scene_file.h"

namespace pipeflow::worker {

namespace {
void set(v1::Vec3& out, const Eigen::Vector3d& v) {
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
}

v1::Scene state_scene(const v1::Scene& resolved, const dem::Simulation& sim) {
  v1::Scene scene = resolved;
  v1::Particles& particles = *scene.mutable_particles();
  particles.clear_fill_fraction();
  particles.clear_count();
  particles.clear_radial_speed();
  particles.clear_bodies();
  for (std::size_t i = 0; i < sim.size(); ++i) {
    v1::Body& body = *particles.add_bodies();
    set(*body.mutable_position(), sim.positions()[i]);
    set(*body.mutable_velocity(), sim.velocities()[i]);
    set(*body.mutable_angular_velocity(), sim.angular_velocities()[i]);
  }
  scene.mutable_run()->clear_startup();
  scene.mutable_measure()->clear_settle_time();  // statistics start at once: the state is the start
  return scene;
}
}  // namespace

void save_state_scene(const std::filesystem::path& path, const v1::Scene& resolved, const dem::Simulation& sim,
                const std::string& origin) {
  const std::string text = scene::print_scene(state_scene(resolved, sim));

  char time[32];
  std::snprintf(time, sizeof time, "%.17g", sim.time());
  const std::string header = "# pipeflow-worker state of " + origin + " at t = " + time + " s (step " +
                             std::to_string(sim.step()) + "), " + std::to_string(sim.size()) + " bodies.\n";
  write_file_whole(path, header +
                             "# Every default is written out; the startup is over and dropped. Contact spring history "
                             "is not kept.\n" +
                             text);
}

}  // namespace pipeflow::worker
