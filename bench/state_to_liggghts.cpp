// Prepares one timed benchmark run from a pipeflow state, the same for pipeflow and for LIGGGHTS 3.8.
// The state is a Scene with explicit bodies (what `pipeflow-worker run --save-state` writes). From it
// this writes
//   --data FILE   a LIGGGHTS `read_data` file: grains of type 1 with their velocities and angular
//                 velocities, the texture beads as particles of type 2 (frozen by bench/liggghts/pipe.in);
//   --vars FILE   a LIGGGHTS `include` file of variables: material, wall radius, timestep, gravity, skin;
//   --scene FILE  the pipeflow scene to time: the same bodies, no startup phase, run.duration = steps
//                 timesteps, and a run that does not stop when jammed.
//
//   pipeflow_state_to_liggghts STATE --steps N --data FILE --vars FILE --scene FILE [--random]
//
// STATE is a Scene in protobuf text format or JSON. --random ignores its bodies and places the scene's
// particles.count (or fill_fraction's count) grains at random without overlap, falling at 1 m/s (to try
// both codes without a steady state).
// Only what LIGGGHTS runs the same way is accepted: the stock `model hertz` (normal_damping
// CONSTANT_RESTITUTION) with `tangential history` (friction_cap SPRING) and an explicit run.timestep;
// anything else is refused with exit code 2. A startup phase is dropped: a state runs on the scene's
// main texture.
#include <CLI/CLI.hpp>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/texture.h"
#include "pipeflow/v1/scene.pb.h"

namespace {

namespace pb = pipeflow::v1;
namespace dem = pipeflow::dem;

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

pb::Scene read_scene(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BadInput("cannot open " + path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  pb::Scene scene;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '{') {
    const auto status = google::protobuf::util::JsonStringToMessage(text, &scene);
    if (!status.ok()) throw BadInput(path + ": " + std::string(status.message()));
  } else if (!google::protobuf::TextFormat::ParseFromString(text, &scene)) {
    throw BadInput(path + ": not a Scene in protobuf text format (see the parser's message above)");
  }
  return scene;
}

dem::TextureSpec texture_spec(const pb::Texture& t) {
  dem::TextureSpec spec;
  const pb::BeadTexture* beads = nullptr;
  switch (t.kind_case()) {
    case pb::Texture::kHelix: spec.kind = dem::TextureKind::helix; beads = &t.helix(); break;
    case pb::Texture::kRings: spec.kind = dem::TextureKind::rings; beads = &t.rings(); break;
    case pb::Texture::kRandom: spec.kind = dem::TextureKind::random; beads = &t.random(); break;
    case pb::Texture::kLine: spec.kind = dem::TextureKind::line; beads = &t.line(); break;
    case pb::Texture::KIND_NOT_SET: return spec;
  }
  if (!beads->has_wavelength() || !(beads->wavelength() > 0))
    throw BadInput("texture: wavelength must be given and > 0");
  spec.wavelength = beads->wavelength();
  if (beads->has_beads_per_wavelength()) spec.beads_per_wavelength = beads->beads_per_wavelength();
  if (beads->has_bead_diameter_ratio()) spec.bead_diameter_ratio = beads->bead_diameter_ratio();
  if (beads->has_start_angle()) spec.start_angle = beads->start_angle();
  return spec;
}

struct Grain {
  double x, y, z, vx, vy, vz, wx, wy, wz;
};

// N grains at random without overlap (with each other, the wall and the beads' reach), v_z = -1 m/s.
std::vector<Grain> random_grains(std::size_t n, double radius, double wall_radius, double bead_radius,
                                 double length, std::uint64_t seed) {
  const double r_max = wall_radius - 2.0 * bead_radius - radius;
  if (r_max <= 0) throw BadInput("--random: no room for a grain inside the wall");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double cell = 2.0 * radius;
  const int cells = std::max(1, static_cast<int>(length / cell));
  std::vector<std::vector<std::size_t>> by_cell(cells);
  std::vector<Grain> grains;
  for (std::size_t tries = 0; grains.size() < n; ++tries) {
    if (tries > 1000 * n) throw BadInput("--random: cannot place that many grains without overlap");
    const double r = r_max * std::sqrt(u(rng));
    const double a = 2.0 * std::numbers::pi * u(rng);
    Grain g{r * std::cos(a), r * std::sin(a), length * u(rng), 0.01 * (2 * u(rng) - 1), 0, -1.0, 0, 0, 0};
    const int c = std::min(cells - 1, static_cast<int>(g.z / cell));
    bool free = true;
    for (int dc = -1; dc <= 1 && free; ++dc) {
      for (std::size_t j : by_cell[(c + dc + cells) % cells]) {
        double dz = std::abs(g.z - grains[j].z);
        dz = std::min(dz, length - dz);
        const double dx = g.x - grains[j].x, dy = g.y - grains[j].y;
        if (dx * dx + dy * dy + dz * dz < cell * cell) { free = false; break; }
      }
    }
    if (!free) continue;
    by_cell[c].push_back(grains.size());
    grains.push_back(g);
  }
  return grains;
}

double wrap(double z, double length) {
  double w = std::fmod(z, length);
  if (w < 0) w += length;
  return w >= length ? 0.0 : w;
}

struct Options {
  std::string state, data, vars, scene;
  long steps = 0;
  bool random = false;
};

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out || !(out << text) || !out.flush()) throw BadInput("cannot write " + path);
}

int convert(const Options& opt) {
  const pb::Scene scene = read_scene(opt.state);

  const pb::Material& mat = scene.material();
  if (mat.normal_damping() != pb::CONSTANT_RESTITUTION)
    throw BadInput("material.normal_damping must be CONSTANT_RESTITUTION (LIGGGHTS `model hertz`)");
  if (mat.friction_cap() != pb::SPRING)
    throw BadInput("material.friction_cap must be SPRING (LIGGGHTS `tangential history`)");
  if (mat.bead_damping() == pb::PARTICLE_VALUES)
    throw BadInput("material.bead_damping PARTICLE_VALUES has no LIGGGHTS equivalent");
  if (!scene.run().has_timestep()) throw BadInput("run.timestep must be given explicitly");

  const pb::Particles& p = scene.particles();
  const double d = p.has_diameter() ? p.diameter() : 1.2e-3;
  const double density = p.has_density() ? p.density() : 2650.0;
  const pb::Pipe& pipe = scene.pipe();
  const double length = pipe.has_length() ? pipe.length() : 1.0;
  const double diameter = pipe.has_diameter() ? pipe.diameter()
                          : (pipe.has_diameter_ratio() ? pipe.diameter_ratio() : 4.0) * d;
  const std::uint64_t seed = scene.has_seed() ? scene.seed() : 1;
  const dem::WallGeometry wall = dem::make_wall(texture_spec(scene.texture()), diameter, length, seed);
  const double wall_radius = 0.5 * wall.diameter;
  const double bead_radius = 0.5 * wall.bead_diameter;

  std::vector<Grain> grains;
  if (opt.random) {
    double count = p.count();
    if (p.has_fill_fraction())  // N = Vf (pi D^2 L / 4) / (pi d^3 / 6)
      count = std::round(1.5 * p.fill_fraction() * diameter * diameter * length / (d * d * d));
    if (!(count > 0)) throw BadInput("--random: particles.count or particles.fill_fraction must be > 0");
    grains = random_grains(static_cast<std::size_t>(count), 0.5 * d, wall_radius, bead_radius, length,
                           seed);
  } else {
    if (p.bodies().empty()) throw BadInput("particles.bodies: the state has no bodies (or use --random)");
    for (const pb::Body& b : p.bodies())
      grains.push_back({b.position().x(), b.position().y(), b.position().z(), b.velocity().x(),
                        b.velocity().y(), b.velocity().z(), b.angular_velocity().x(),
                        b.angular_velocity().y(), b.angular_velocity().z()});
  }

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
  for (const Grain& g : grains)
    data << id++ << " 1 " << d << ' ' << density << ' ' << g.x << ' ' << g.y << ' ' << wrap(g.z, length)
         << '\n';
  for (const auto& b : wall.beads)
    data << id++ << " 2 " << wall.bead_diameter << ' ' << density << ' ' << b.x() << ' ' << b.y() << ' '
         << wrap(b.z(), length) << '\n';
  data << "\nVelocities\n\n";
  id = 1;
  for (const Grain& g : grains)
    data << id++ << ' ' << g.vx << ' ' << g.vy << ' ' << g.vz << ' ' << g.wx << ' ' << g.wy << ' ' << g.wz
         << '\n';
  for (std::size_t k = 0; k < wall.beads.size(); ++k) data << id++ << " 0 0 0 0 0 0\n";
  write_file(opt.data, data.str());

  const double skin = (scene.run().has_neighbor_skin() ? scene.run().neighbor_skin() : 0.3) * d;
  std::ostringstream vars;
  vars.precision(17);
  vars << "# LIGGGHTS variables for " << opt.data << ", written by pipeflow_state_to_liggghts\n"
       << "variable grains equal " << grains.size() << '\n'
       << "variable beads equal " << wall.beads.size() << '\n'
       << "variable wall_radius equal " << wall_radius << '\n'
       << "variable youngs equal " << (mat.has_young_modulus() ? mat.young_modulus() : 1e8) << '\n'
       << "variable poisson equal " << (mat.has_poisson_ratio() ? mat.poisson_ratio() : 0.24) << '\n'
       << "variable restitution equal " << (mat.has_restitution() ? mat.restitution() : 0.5) << '\n'
       << "variable friction equal " << (mat.has_friction() ? mat.friction() : 0.5) << '\n'
       << "variable timestep equal " << scene.run().timestep() << '\n'
       << "variable gravity equal " << (scene.run().has_gravity() ? scene.run().gravity() : 9.81) << '\n'
       << "variable skin equal " << skin << '\n';
  write_file(opt.vars, vars.str());

  // The pipeflow side: the same bodies, no startup, exactly `steps` timesteps, never stopped by a jam.
  pb::Scene timed = scene;
  pb::Particles* tp = timed.mutable_particles();
  tp->clear_fill_fraction();
  tp->clear_count();
  tp->clear_radial_speed();
  tp->clear_bodies();
  for (const Grain& g : grains) {
    pb::Body* b = tp->add_bodies();
    b->mutable_position()->set_x(g.x);
    b->mutable_position()->set_y(g.y);
    b->mutable_position()->set_z(wrap(g.z, length));
    b->mutable_velocity()->set_x(g.vx);
    b->mutable_velocity()->set_y(g.vy);
    b->mutable_velocity()->set_z(g.vz);
    b->mutable_angular_velocity()->set_x(g.wx);
    b->mutable_angular_velocity()->set_y(g.wy);
    b->mutable_angular_velocity()->set_z(g.wz);
  }
  pb::Run* run = timed.mutable_run();
  run->clear_startup();
  run->set_duration(static_cast<double>(opt.steps) * scene.run().timestep());
  pb::Measure* measure = timed.mutable_measure();
  measure->clear_settle_time();
  measure->clear_snapshot_interval();
  measure->mutable_jam()->set_continue_after_jam(true);
  std::string text;
  google::protobuf::TextFormat::Printer printer;
  printer.PrintToString(timed, &text);
  write_file(opt.scene, "# Timed benchmark run from " + opt.state + ", written by pipeflow_state_to_liggghts\n" + text);

  std::cout << grains.size() << " grains, " << wall.beads.size() << " beads, wall diameter "
            << wall.diameter << " m, " << opt.steps << " steps\n";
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
  app.add_flag("--random", opt.random, "place the scene's grains at random instead of its bodies");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    return convert(opt);
  } catch (const BadInput& e) {
    std::cerr << "pipeflow_state_to_liggghts: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pipeflow_state_to_liggghts: " << e.what() << '\n';
    return 1;
  }
}
