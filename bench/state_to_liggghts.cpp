// Prepares one timed benchmark run from a pipeflow state, the same for pipeflow and for LIGGGHTS 3.8.
// The state is a Scene with explicit bodies (what `pipeflow-worker run --save-scene` writes). From it
// this writes
//   --data FILE   a LIGGGHTS `read_data` file: grains of type 1 with their velocities and angular
//                 velocities, the texture beads as particles of type 2 (frozen by bench/liggghts/pipe.in);
//   --vars FILE   a LIGGGHTS `include` file of variables: material, wall radius, timestep, gravity, skin,
//                 and (for bench/compare_liggghts.sh, unused by LIGGGHTS) grain mass and pipe length;
//   --scene FILE  the pipeflow scene to time: the same bodies, no startup phase, run.duration = steps
//                 timesteps, statistics from the start, and a run that does not stop when jammed.
//
//   pipeflow_state_to_liggghts STATE --steps N --data FILE --vars FILE --scene FILE [--random] [--lammps]
//
// STATE is read, defaulted and validated as pipeflow-worker does (exit 2 on a bad scene); the wall,
// its beads and the timestep are the core's. --random takes pipeflow's own random initial state of the
// scene (particles.fill_fraction or count) instead of its bodies, to try both codes without a steady
// state. Only what LIGGGHTS runs the same way is accepted: the stock `model hertz` (normal_damping
// CONSTANT_RESTITUTION, normal_force_clip false) with `tangential history` (friction_cap SPRING). A
// startup phase is dropped: a state runs on the scene's main texture.
// --lammps: for LAMMPS `pair_style granular` (bench/lammps/pipe.in) instead, which runs the paper's
// model (normal_damping VISCOELASTIC, friction_cap TOTAL, normal_force_clip true; docs/physics.md §13): the same files, with the
// LAMMPS constants added to the variables (damp_pp, damp_pw, damp_pb: the viscoelastic eta_n0 =
// gamma_n / (m_eff sqrt(R_eff xi)); kt_mindlin: 8 G*; wall_youngs: the Young's modulus to give
// `fix wall/gran granular hertz/material` so that its contact modulus is E*, see below).
#include <CLI/CLI.hpp>
#include <google/protobuf/text_format.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/errors.h"
#include "dem/simulation.h"
#include "scene/scene_error.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace {

namespace v1 = pipeflow::v1;
namespace dem = pipeflow::dem;
namespace scene = pipeflow::scene;

struct Options {
  std::string state, data, vars, scene;
  long steps = 0;
  bool random = false;
  bool lammps = false;
};

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text) || !out.flush()) throw std::runtime_error("cannot write " + path);
}

double wrap(double z, double length) {
  double w = std::fmod(z, length);
  if (w < 0) w += length;
  return w >= length ? 0.0 : w;
}

int convert(const Options& opt) {
  const scene::PreparedScene prepared = scene::prepare_scene(scene::read_scene_file(opt.state));
  const v1::Scene& resolved = prepared.resolved;
  const dem::SceneSpec& spec = prepared.spec;
  const dem::Derived& derived = prepared.derived;

  const v1::Material& mat = resolved.material();
  if (opt.lammps) {
    if (mat.normal_damping() != v1::VISCOELASTIC)
      throw scene::SceneError("material.normal_damping", "must be VISCOELASTIC (LAMMPS `damping viscoelastic`)");
    if (mat.friction_cap() != v1::TOTAL)
      throw scene::SceneError("material.friction_cap", "must be TOTAL (LAMMPS `tangential mindlin`)");
    if (!mat.normal_force_clip())
      throw scene::SceneError("material.normal_force_clip", "must be true (LAMMPS `limit_damping`)");
  } else {
    if (mat.normal_damping() != v1::CONSTANT_RESTITUTION)
      throw scene::SceneError("material.normal_damping", "must be CONSTANT_RESTITUTION (LIGGGHTS `model hertz`)");
    if (mat.friction_cap() != v1::SPRING)
      throw scene::SceneError("material.friction_cap", "must be SPRING (LIGGGHTS `tangential history`)");
    if (mat.normal_force_clip())
      throw scene::SceneError("material.normal_force_clip", "must be false (LIGGGHTS `limitForce off`)");
  }
  if (mat.bead_damping() != v1::SAME_RESTITUTION)
    throw scene::SceneError("material.bead_damping", "must be SAME_RESTITUTION (LIGGGHTS has no other)");

  std::vector<dem::BodyState> grains;
  if (opt.random) {
    const dem::Simulation initial(spec);  // pipeflow's placement of the scene's random filling
    for (std::size_t i = 0; i < initial.size(); ++i)
      grains.push_back({initial.positions()[i], initial.velocities()[i], initial.angular_velocities()[i]});
  } else {
    if (spec.bodies.empty())
      throw scene::SceneError("particles.bodies", "the state has no bodies (or use --random)");
    grains = spec.bodies;
  }

  const double d = spec.particle_diameter;
  const double length = spec.pipe_length;
  const dem::WallGeometry& wall = derived.wall;  // the wall after any startup
  const double wall_radius = 0.5 * wall.diameter;
  const double bead_radius = 0.5 * wall.bead_diameter;

  // Fixed boundaries in x and y: the box must hold every grain and bead; the wall keeps them inside.
  const double half = 1.05 * (wall_radius + std::max(0.5 * d, bead_radius));
  std::ostringstream data;
  data.precision(17);
  data << "pipeflow state " << opt.state << " (grains type 1, texture beads type 2)\n\n"
       << grains.size() + wall.beads.size() << " atoms\n2 atom types\n\n"
       << -half << ' ' << half << " xlo xhi\n"
       << -half << ' ' << half << " ylo yhi\n"
       << 0.0 << ' ' << length << " zlo zhi\n\nAtoms\n\n";
  std::size_t id = 1;
  for (const dem::BodyState& g : grains)
    data << id++ << " 1 " << d << ' ' << spec.material.density << ' ' << g.position.x() << ' '
         << g.position.y() << ' ' << wrap(g.position.z(), length) << '\n';
  for (const auto& b : wall.beads)
    data << id++ << " 2 " << wall.bead_diameter << ' ' << spec.material.density << ' ' << b.x() << ' '
         << b.y() << ' ' << wrap(b.z(), length) << '\n';
  data << "\nVelocities\n\n";
  id = 1;
  for (const dem::BodyState& g : grains) {
    const auto& v = g.velocity;
    const auto& w = g.angular_velocity;
    data << id++ << ' ' << v.x() << ' ' << v.y() << ' ' << v.z() << ' ' << w.x() << ' ' << w.y() << ' '
         << w.z() << '\n';
  }
  for (std::size_t k = 0; k < wall.beads.size(); ++k) data << id++ << " 0 0 0 0 0 0\n";
  write_file(opt.data, data.str());

  const dem::Material& m = spec.material;
  std::ostringstream vars;
  vars.precision(17);
  vars << "# LIGGGHTS variables for " << opt.data << ", written by pipeflow_state_to_liggghts\n"
       << "variable grains equal " << grains.size() << '\n'
       << "variable beads equal " << wall.beads.size() << '\n'
       << "variable wall_radius equal " << wall_radius << '\n'
       << "variable youngs equal " << m.young_modulus << '\n'
       << "variable poisson equal " << m.poisson_ratio << '\n'
       << "variable restitution equal " << m.restitution << '\n'
       << "variable friction equal " << m.friction << '\n'
       << "variable timestep equal " << derived.timestep << '\n'
       << "variable gravity equal " << spec.gravity << '\n'
       << "variable skin equal " << spec.neighbor_skin * d << '\n'
       << "variable grain_mass equal " << derived.particle_mass << '\n'
       << "variable length equal " << length << '\n';
  if (opt.lammps) {
    // LAMMPS `damping viscoelastic`: F_damp = eta_n0 m_eff a v_n with a = sqrt(R_eff xi), so eta_n0 =
    // gamma_n / (m_eff a) = damp_n / (m_eff sqrt(R_eff)) (= 2 E* A_n / m_eff), one per contact type.
    const auto eta = [](const dem::ContactParams& c) {
      return c.m_eff > 0 && c.r_eff > 0 ? c.damp_n / (c.m_eff * std::sqrt(c.r_eff)) : 0.0;
    };
    const dem::ContactParams& pw = derived.particle_wall;
    // The contact modulus E* = rho_el / (4/3 sqrt(R_eff)). fix wall/gran granular hertz/material of
    // LAMMPS 29 Sep 2021 (Debian's) takes it as E / (2 (1 - nu)) rather than E / (2 (1 - nu^2)), so it
    // is given E = 2 (1 - nu) E* (a sphere hitting a flat wall then rebounds with pipeflow's e).
    const double e_star = pw.rho_el / (4.0 / 3.0 * std::sqrt(pw.r_eff));
    vars << "variable damp_pp equal " << eta(derived.particle_particle) << '\n'
         << "variable damp_pw equal " << eta(pw) << '\n'
         << "variable damp_pb equal " << eta(derived.particle_bead) << '\n'
         << "variable kt_mindlin equal " << pw.kt_coeff / std::sqrt(pw.r_eff) << '\n'
         << "variable wall_youngs equal " << 2.0 * (1.0 - m.poisson_ratio) * e_star << '\n';
  }
  write_file(opt.vars, vars.str());

  // The pipeflow side: the same bodies, no startup, exactly `steps` timesteps, never stopped by a jam.
  v1::Scene timed = resolved;
  v1::Particles* particles = timed.mutable_particles();
  particles->clear_fill_fraction();
  particles->clear_count();
  particles->clear_radial_speed();
  particles->clear_bodies();
  for (const dem::BodyState& g : grains) {
    v1::Body* b = particles->add_bodies();
    b->mutable_position()->set_x(g.position.x());
    b->mutable_position()->set_y(g.position.y());
    b->mutable_position()->set_z(wrap(g.position.z(), length));
    b->mutable_velocity()->set_x(g.velocity.x());
    b->mutable_velocity()->set_y(g.velocity.y());
    b->mutable_velocity()->set_z(g.velocity.z());
    b->mutable_angular_velocity()->set_x(g.angular_velocity.x());
    b->mutable_angular_velocity()->set_y(g.angular_velocity.y());
    b->mutable_angular_velocity()->set_z(g.angular_velocity.z());
  }
  v1::Run* run = timed.mutable_run();
  run->clear_startup();
  run->set_timestep(derived.timestep);
  run->set_duration(static_cast<double>(opt.steps) * derived.timestep);
  v1::Measure* measure = timed.mutable_measure();
  measure->set_settle_time(0);
  measure->set_snapshot_interval(0);
  measure->mutable_jam()->set_continue_after_jam(true);
  std::string text;
  google::protobuf::TextFormat::PrintToString(timed, &text);
  write_file(opt.scene, "# Timed benchmark run from " + opt.state + ", written by pipeflow_state_to_liggghts\n" + text);

  std::cout << grains.size() << " grains, " << wall.beads.size() << " beads, wall diameter "
            << wall.diameter << " m, timestep " << derived.timestep << " s, " << opt.steps << " steps\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Prepares a pipeflow state for a timed run in pipeflow and in LIGGGHTS 3.8."};
  Options opt;
  app.add_option("state", opt.state, "pipeflow scene with explicit bodies (text format or JSON)")
      ->required()->check(CLI::ExistingFile);
  app.add_option("--steps", opt.steps, "timesteps of the timed run")->required()->check(CLI::PositiveNumber);
  app.add_option("--data", opt.data, "LIGGGHTS read_data file to write")->required();
  app.add_option("--vars", opt.vars, "LIGGGHTS include file of variables to write")->required();
  app.add_option("--scene", opt.scene, "pipeflow scene of the timed run to write")->required();
  app.add_flag("--random", opt.random, "take pipeflow's random initial state of the scene instead of its bodies");
  app.add_flag("--lammps", opt.lammps,
               "for LAMMPS pair_style granular: the paper's model, and the LAMMPS constants in the variables");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return convert(opt);
  } catch (const scene::SceneError& e) {
    std::cerr << "pipeflow_state_to_liggghts: " << e.what() << '\n';
    return 2;
  } catch (const dem::ConfigError& e) {
    std::cerr << "pipeflow_state_to_liggghts: bad scene: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pipeflow_state_to_liggghts: " << e.what() << '\n';
    return 1;
  }
}
