// A program built against the installed DEM core alone (pipeflow::dem): a sphere in free fall on the
// pipe's axis, which touches nothing, and a random filling of a textured pipe falling under gravity.
// Exits 0 when both come out as the physics says, 1 (with the reasons on stderr) otherwise.
#include <cmath>
#include <cstdio>
#include <exception>

#include "dem/scene_spec.h"
#include "dem/simulation.h"

using pipeflow::dem::BodyState;
using pipeflow::dem::SceneSpec;
using pipeflow::dem::Simulation;
using pipeflow::dem::TextureKind;

namespace {

int failures = 0;

void expect(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "FAIL: %s\n", what);
    ++failures;
  }
}

// Velocity Verlet is exact under a constant force, so after n steps the sphere's velocity is -g t and
// its drop g t^2 / 2 up to rounding. The velocity is 4000 half kicks, each off by at most one rounding
// (4000 x 1.1e-16 = 4.4e-13 of it: the test allows 1e-12); the drop is read off z = 0.5 m, whose last
// bit is 6e-12 of the 9 um drop, so 2000 steps of it allow 1e-9 (it is 2e-12 off here).
void free_fall() {
  SceneSpec scene;
  scene.duration = 1;
  BodyState sphere;
  sphere.position = {0, 0, 0.5};
  scene.bodies = {sphere};
  Simulation sim(scene);
  sim.advance(2000);

  const double t = sim.time();
  const double g = scene.gravity;
  const double vz = sim.velocities()[0].z();
  const double z = sim.positions()[0].z() + sim.images()[0] * scene.pipe_length;
  expect(t > 0 && std::abs(t - 2000 * sim.derived().timestep) <= 1e-12 * t, "time is 2000 timesteps");
  expect(std::abs(vz + g * t) <= 1e-12 * g * t, "free-fall velocity is -g t");
  expect(std::abs((0.5 - z) - 0.5 * g * t * t) <= 1e-9 * 0.5 * g * t * t, "free-fall drop is g t^2 / 2");
  expect(sim.positions()[0].head<2>().norm() == 0, "the sphere stays on the axis");
}

// 40 spheres at random in a 2 cm pipe with a helix of beads: every sphere stays inside the wall, and
// gravity has done work on them.
void filled_pipe() {
  SceneSpec scene;
  scene.count = 40;
  scene.pipe_length = 0.02;
  scene.duration = 1;
  scene.texture.kind = TextureKind::helix;
  scene.texture.wavelength = 0.01;
  Simulation sim(scene);
  expect(sim.size() == 40, "the filling places 40 spheres");
  sim.advance(5000);

  const double radius = 0.5 * scene.particle_diameter;
  const double reach = 0.5 * sim.wall().diameter - radius + scene.max_overlap * radius;
  bool finite = true, inside = true;
  for (const auto& p : sim.positions()) {
    finite = finite && p.allFinite();
    inside = inside && p.head<2>().norm() <= reach;
  }
  expect(finite, "every position is finite");
  expect(inside, "every sphere is inside the wall");
  const double kinetic = sim.kinetic_energy_translational();
  expect(std::isfinite(kinetic) && kinetic > 0, "the spheres move");
  expect(sim.gravity_work() > 0, "gravity did work");
}

}  // namespace

int main() {
  try {
    free_fall();
    filled_pipe();
  } catch (const std::exception& e) {  // ConfigError, InstabilityError
    std::fprintf(stderr, "FAIL: %s\n", e.what());
    return 1;
  }
  if (failures > 0) return 1;
  std::printf("pipeflow_consumer: free fall and a filled pipe as expected\n");
  return 0;
}
