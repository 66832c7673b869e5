#include "scene/scene_validation.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <google/protobuf/util/message_differencer.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "common/six_digits.h"
#include "dem/limits.h"
#include "dem/restitution.h"
#include "scene/scene_defaults.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace pipeflow::scene {

namespace {
namespace pb = google::protobuf;
namespace limits = dem::limits;

// Beyond this many problems of one kind (overlapping bodies, say) the rest are counted, not listed.
constexpr std::size_t kListedBodyProblems = 10;
// Each sample holds three values per slab; more slabs than this would not fit in memory.
constexpr double kMaxSlabs = 1e6;
// A run of more steps would not end: 1e12 steps of 3000 particles take years on one core.
constexpr double kMaxSteps = 1e12;

// A value as given: the shortest text that reads back the same.
std::string number(double value) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general).ptr;
  return std::string(buffer, end);
}

std::string with_unit(double value, std::string_view unit) {
  return unit.empty() ? number(value) : number(value) + " " + std::string(unit);
}

// A computed value (a distance, an overlap), to six digits: free of rounding noise.
std::string approx(double value, std::string_view unit = "") {
  return unit.empty() ? six_digits(value) : six_digits(value) + " " + std::string(unit);
}

// Collects problems; each range check names the field, its value and what is allowed. Non-finite
// values are reported once by the walk over all fields, so the range checks skip them.
class Checker {
 public:
  void add(std::string field, std::string message) {
    problems_.push_back({std::move(field), std::move(message)});
  }

  void check(bool ok, const std::string& field, double value, std::string_view unit,
             const std::string& allowed) {
    if (std::isfinite(value) && !ok) add(field, "is " + with_unit(value, unit) + "; " + allowed);
  }
  void positive(const std::string& field, double value, std::string_view unit) {
    check(value > 0, field, value, unit, "must be > 0");
  }
  void non_negative(const std::string& field, double value, std::string_view unit) {
    check(value >= 0, field, value, unit, "must be >= 0");
  }

  std::vector<SceneProblem> take() { return std::move(problems_); }

 private:
  std::vector<SceneProblem> problems_;
};

// Every double that is NaN or Inf and every enum number without a name, anywhere in the message.
void check_values(const pb::Message& message, const std::string& prefix, Checker& checker) {
  const pb::Reflection& reflection = *message.GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  reflection.ListFields(message, &fields);
  for (const pb::FieldDescriptor* field : fields) {
    const int count = field->is_repeated() ? reflection.FieldSize(message, field) : 1;
    for (int i = 0; i < count; ++i) {
      std::string path = prefix + field->name();
      if (field->is_repeated()) path += '[' + std::to_string(i) + ']';
      switch (field->cpp_type()) {
        case pb::FieldDescriptor::CPPTYPE_DOUBLE: {
          const double value = field->is_repeated() ? reflection.GetRepeatedDouble(message, field, i)
                                                    : reflection.GetDouble(message, field);
          if (!std::isfinite(value)) checker.add(path, "is " + number(value) + "; must be a finite number");
          break;
        }
        case pb::FieldDescriptor::CPPTYPE_ENUM: {
          const int value = reflection.GetEnumValue(message, field);  // the scene has no repeated enums
          if (field->enum_type()->FindValueByNumber(value) == nullptr)
            checker.add(
                path, "is " + std::to_string(value) + "; must be one of " + value_names(*field->enum_type()));
          break;
        }
        case pb::FieldDescriptor::CPPTYPE_MESSAGE:
          check_values(field->is_repeated() ? reflection.GetRepeatedMessage(message, field, i)
                                            : reflection.GetMessage(message, field),
                       path + ".", checker);
          break;
        default: break;
      }
    }
  }
}

std::string texture_path(const std::string& prefix, const v1::Texture& texture) {
  return prefix + "." + texture.GetDescriptor()->FindFieldByNumber(texture.kind_case())->name();
}

void check_texture(const v1::Texture& texture, const std::string& prefix, const v1::Scene& s,
                   Checker& checker) {
  const v1::BeadTexture* beads = selected_beads(texture);
  if (beads == nullptr) return;
  const std::string path = texture_path(prefix, texture);
  const double d = s.particles().diameter(), D = nominal_pipe_diameter(s);
  if (!beads->has_wavelength()) {
    checker.add(path + ".wavelength",
                "is not given; required for a " + path.substr(prefix.size() + 1) + " texture");
  } else {
    checker.positive(path + ".wavelength", beads->wavelength(), "m");
    const double bead_count = beads->beads_per_wavelength() * s.pipe().length() / beads->wavelength();
    checker.check(!(beads->wavelength() > 0) || bead_count <= limits::kMaxBodies, path + ".wavelength",
                  beads->wavelength(), "m",
                  "gives " + approx(bead_count) + " beads; at most " + number(limits::kMaxBodies) + " are allowed");
  }
  if (beads->beads_per_wavelength() < limits::kMinBeadsPerWavelength)
    checker.add(path + ".beads_per_wavelength",
                "is 0; must be at least " + number(limits::kMinBeadsPerWavelength));
  // A particle must pass between beads on opposite sides: D - ds > d.
  const double ratio = beads->bead_diameter_ratio();
  checker.check(
      ratio > 0 && D * (1 - ratio) > d, path + ".bead_diameter_ratio", ratio, "",
      "must lie in (0, 1 - d/D) = (0, " + approx(1 - d / D) +
          "): beads larger than that leave no room for a particle of diameter d = " + with_unit(d, "m") +
          " between opposite beads of the pipe of diameter D = " + approx(D, "m"));
}

void check_particles(const v1::Scene& given, const v1::Scene& s, Checker& checker) {
  const v1::Particles& p = s.particles();
  checker.positive("particles.diameter", p.diameter(), "m");
  checker.positive("particles.density", p.density(), "kg/m^3");
  checker.non_negative("particles.radial_speed", p.radial_speed(), "m/s");

  const v1::Particles& g = given.particles();
  std::vector<std::string> sources;
  if (g.has_fill_fraction()) sources.push_back("fill_fraction");
  if (g.has_count()) sources.push_back("count");
  if (!g.bodies().empty()) sources.push_back("bodies");
  if (sources.size() != 1) {
    const std::string named =
        std::accumulate(sources.begin(), sources.end(), std::string(),
                        [](std::string a, const std::string& b) { return a.empty() ? b : a + " and " + b; });
    checker.add("particles", (sources.empty() ? "gives no particles" : "gives " + named) +
                                 "; give exactly one of fill_fraction, count or bodies");
  }

  const double d = p.diameter(), D = nominal_pipe_diameter(s), L = s.pipe().length();
  if (!(d > 0 && D > 0 && L > 0)) return;  // the counts below need a valid geometry
  const double spheres_filling_pipe = pipe_volume_in_particles(D, L, d);
  if (!std::isfinite(spheres_filling_pipe)) {
    checker.add("particles.diameter", "is " + with_unit(d, "m") + ", so small that the pipe holds " +
                                          approx(spheres_filling_pipe) + " particle volumes: sizes are in m");
    return;
  }
  if (g.has_fill_fraction()) {
    const double vf = p.fill_fraction();
    checker.check(vf > 0 && vf <= kMaxFillFraction, "particles.fill_fraction", vf, "",
                  "must lie in (0, " + number(kMaxFillFraction) + "] (random close packing)");
    const double n = std::round(vf * spheres_filling_pipe);
    checker.check(vf <= 0 || n >= 1, "particles.fill_fraction", vf, "",
                  "gives N = 0 particles in this pipe (N = Vf * pipe volume / particle volume, rounded)");
    checker.check(n <= limits::kMaxBodies, "particles.fill_fraction", vf, "",
                  "gives N = " + number(n) + " particles; at most " + number(limits::kMaxBodies) + " are allowed");
  }
  if (g.has_count()) {
    const double vf = p.count() / spheres_filling_pipe;
    checker.check(p.count() >= 1 && p.count() <= limits::kMaxBodies, "particles.count", p.count(), "",
                  "must lie in [1, " + number(limits::kMaxBodies) + "]");
    checker.check(vf <= kMaxFillFraction, "particles.count", p.count(), "",
                  "fills " + approx(vf) + " of the pipe volume; at most " + number(kMaxFillFraction) +
                      " (random close packing) is possible");
  }
  checker.check(p.bodies_size() <= limits::kMaxBodies, "particles.bodies", p.bodies_size(), "entries",
                "at most " + number(limits::kMaxBodies) + " are allowed");
}

// Problems of explicit bodies: the first few listed, the rest counted (a bad state has thousands).
class BodyReport {
 public:
  explicit BodyReport(Checker& checker) : checker_(checker) {}
  static std::string name(int i) { return "particles.bodies[" + std::to_string(i) + "]"; }
  void operator()(std::string field, std::string message) {
    if (reported_++ < kListedBodyProblems) checker_.add(std::move(field), std::move(message));
  }
  void finish() {
    if (reported_ > kListedBodyProblems)
      checker_.add("particles.bodies",
                   "... and " + std::to_string(reported_ - kListedBodyProblems) + " more problems of bodies");
  }

 private:
  Checker& checker_;
  std::size_t reported_ = 0;
};

// Explicit bodies: inside the pipe and apart from each other. Overlaps up to the run's overlap limit
// (max_overlap R) are accepted, so that a saved state, whose contacts overlap a little, loads again.
void check_bodies(const v1::Scene& s, Checker& checker) {
  const auto& bodies = s.particles().bodies();
  const double d = s.particles().diameter(), R = 0.5 * d, D = nominal_pipe_diameter(s), L = s.pipe().length();
  const double tolerance = s.run().max_overlap() * R;
  if (bodies.empty() || !(d > 0 && D > limits::kMinPipeDiameter * d && L >= limits::kMinPipeLength * d && tolerance > 0))
    return;
  BodyReport report(checker);

  for (int i = 0; i < bodies.size(); ++i) {
    const v1::Vec3& x = bodies[i].position();
    if (!(x.z() >= 0 && x.z() < L))
      report(
          BodyReport::name(i) + ".position.z",
          "is " + with_unit(x.z(), "m") + "; must lie in [0, pipe.length) = [0, " + with_unit(L, "m") + ")");
    const double reach = std::hypot(x.x(), x.y()) + R;
    if (!(reach <= 0.5 * D + tolerance))
      report(BodyReport::name(i) + ".position",
             "reaches " + approx(reach, "m") + " from the axis; a body must lie inside the pipe, radius " +
                 approx(0.5 * D, "m") + " (an overlap with the wall up to max_overlap R = " +
                 approx(tolerance, "m") + " is allowed)");
  }

  // More bodies than fit even at the allowed overlap (hard cores of d - tolerance in the densest
  // packing) must overlap too much; saying so at once also keeps the pair check below linear in N.
  const double core = d - tolerance;
  const double capacity = core > 0 ? 0.7405 * pipe_volume_in_particles(D, L, core) : HUGE_VAL;
  if (static_cast<double>(bodies.size()) > capacity) {
    checker.add("particles.bodies", std::to_string(bodies.size()) + " bodies do not fit in the pipe: at most " +
                                        approx(capacity, "") + " without overlaps beyond max_overlap R");
    return;
  }

  // Sweep along z (periodic): sorted by z, each body meets only the next ones within one diameter.
  std::vector<int> order(bodies.size());
  std::iota(order.begin(), order.end(), 0);
  auto z = [&](int i) { return bodies[i].position().z(); };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return z(a) < z(b); });
  const std::size_t n = order.size();
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t k = a + 1; k < a + n; ++k) {
      const int i = order[a], j = order[k % n];
      const double dz = z(j) - z(i) + (k >= n ? L : 0);  // past the end: the image one length up
      if (dz >= d) break;
      const v1::Vec3 &xi = bodies[i].position(), &xj = bodies[j].position();
      const double distance =
          std::sqrt(std::pow(xi.x() - xj.x(), 2) + std::pow(xi.y() - xj.y(), 2) + dz * dz);
      if (d - distance > tolerance)
        report(BodyReport::name(std::min(i, j)),
               "overlaps " + BodyReport::name(std::max(i, j)) + " by " + approx(d - distance, "m") +
                   " (centres " + approx(distance, "m") +
                   " apart); bodies may overlap by at most max_overlap R = " + approx(tolerance, "m"));
    }
  }
  report.finish();
}

// Explicit bodies against the beads of the wall they start with, with the same tolerance.
void check_bodies_against_beads(const v1::Scene& s, const dem::WallGeometry& wall, Checker& checker) {
  const auto& bodies = s.particles().bodies();
  if (bodies.empty() || wall.beads.empty()) return;
  const double R = 0.5 * s.particles().diameter(), L = s.pipe().length();
  const double contact = R + 0.5 * wall.bead_diameter, tolerance = s.run().max_overlap() * R;
  std::vector<Eigen::Vector3d> beads = wall.beads;
  auto below = [](const Eigen::Vector3d& bead, double z) { return bead.z() < z; };
  std::sort(beads.begin(), beads.end(), [](const auto& a, const auto& b) { return a.z() < b.z(); });
  BodyReport report(checker);
  for (int i = 0; i < bodies.size(); ++i) {
    const v1::Vec3& p = bodies[i].position();
    const Eigen::Vector3d x(p.x(), p.y(), p.z());
    for (const double image : {-L, 0.0, L}) {  // the beads one length below, in place and above
      const Eigen::Vector3d shift(0, 0, image);
      for (auto bead = std::lower_bound(beads.begin(), beads.end(), x.z() - image - contact, below);
           bead != beads.end() && bead->z() < x.z() - image + contact; ++bead) {
        const double overlap = contact - (x - (*bead + shift)).norm();
        if (overlap > tolerance)
          report(BodyReport::name(i),
                 "overlaps the bead at (" + approx(bead->x(), "") + ", " + approx(bead->y(), "") + ", " +
                     approx(bead->z(), "m") + ") by " + approx(overlap, "m") +
                     "; bodies may overlap by at most max_overlap R = " + approx(tolerance, "m"));
      }
    }
  }
  report.finish();
}

void check_material(const v1::Material& m, Checker& checker) {
  checker.positive("material.young_modulus", m.young_modulus(), "Pa");
  checker.check(m.poisson_ratio() > limits::kMinPoissonRatio && m.poisson_ratio() < limits::kMaxPoissonRatio,
                "material.poisson_ratio", m.poisson_ratio(), "",
                "must lie in (" + number(limits::kMinPoissonRatio) + ", " + number(limits::kMaxPoissonRatio) + ")");
  checker.non_negative("material.friction", m.friction(), "");
  checker.check(m.restitution() > 0 && m.restitution() <= limits::kMaxRestitution, "material.restitution",
                m.restitution(), "", "must lie in (0, " + number(limits::kMaxRestitution) + "]");
  checker.positive("material.restitution_speed", m.restitution_speed(), "m/s");
  // The viscoelastic law with the clip takes its A_n from the Padé approximant of e(v*), which ends above
  // 0; every other combination is calibrated on the equation of motion, which covers a narrower range.
  if (!(m.restitution() > 0 && m.restitution() < 1)) return;
  if (m.normal_damping() != v1::CONSTANT_RESTITUTION && m.normal_force_clip())
    checker.check(dem::pade_in_range(m.restitution()), "material.restitution", m.restitution(), "",
                  "must lie in (" + approx(dem::pade_min_restitution()) + ", " + number(limits::kMaxRestitution) +
                      "] with the VISCOELASTIC normal_damping and the clip (the range of the Padé approximant "
                      "of e(v) it inverts)");
  else
    checker.check(m.restitution() >= limits::kMinCalibratedRestitution, "material.restitution", m.restitution(), "",
                  "must be at least " + number(limits::kMinCalibratedRestitution) +
                      " with CONSTANT_RESTITUTION damping or normal_force_clip false");
}

void check_pipe(const v1::Scene& given, const v1::Scene& s, Checker& checker) {
  const v1::Pipe& pipe = s.pipe();
  const double d = s.particles().diameter();
  if (given.pipe().has_diameter() && given.pipe().has_diameter_ratio())
    checker.add("pipe", "gives both diameter and diameter_ratio; give exactly one");
  if (pipe.has_diameter())
    checker.check(pipe.diameter() > limits::kMinPipeDiameter * d, "pipe.diameter", pipe.diameter(), "m",
                  "must be larger than a particle, particles.diameter = " + with_unit(d, "m"));
  else
    checker.check(pipe.diameter_ratio() > limits::kMinPipeDiameter, "pipe.diameter_ratio", pipe.diameter_ratio(),
                  "", "must be > " + number(limits::kMinPipeDiameter) + ": the pipe must be wider than a particle");
  checker.check(pipe.length() >= limits::kMinPipeLength * d, "pipe.length", pipe.length(), "m",
                "must be at least " + number(limits::kMinPipeLength) + " particle diameters = " +
                    approx(limits::kMinPipeLength * d, "m"));
}

void check_run(const v1::Scene& s, Checker& checker) {
  const v1::Run& run = s.run();
  if (!run.has_duration())
    checker.add("run.duration", "is not given; required (s of simulated time)");
  else
    checker.positive("run.duration", run.duration(), "s");
  if (run.has_timestep()) checker.positive("run.timestep", run.timestep(), "s");
  if (run.has_timestep_fraction()) {
    checker.check(run.timestep_fraction() > 0 && run.timestep_fraction() <= 1.0 / limits::kMinStepsPerCollision,
                  "run.timestep_fraction", run.timestep_fraction(), "",
                  "must lie in (0, 1/" + number(limits::kMinStepsPerCollision) +
                      "] (of the collision time T_col(1 m/s))");
    checker.check(!run.has_timestep(), "run.timestep_fraction", run.timestep_fraction(), "",
                  "excludes run.timestep: give one of them");
  }
  checker.check(run.neighbor_skin() > 0 && run.neighbor_skin() <= limits::kMaxNeighborSkin, "run.neighbor_skin",
                run.neighbor_skin(), "",
                "must lie in (0, " + number(limits::kMaxNeighborSkin) + "] (a fraction of the particle diameter)");
  checker.check(run.max_overlap() > 0 && run.max_overlap() <= limits::kMaxOverlapLimit, "run.max_overlap",
                run.max_overlap(), "",
                "must lie in (0, " + number(limits::kMaxOverlapLimit) + "] (a fraction of the particle radius)");
  if (run.has_startup()) {
    const v1::Startup& startup = run.startup();
    if (!startup.has_duration())
      checker.add("run.startup.duration", "is not given; required when run.startup is given");
    else
      checker.check(startup.duration() > 0 && !(startup.duration() >= run.duration()), "run.startup.duration",
                    startup.duration(), "s",
                    "must lie in (0, run.duration) = (0, " + with_unit(run.duration(), "s") + ")");
    check_texture(startup.texture(), "run.startup.texture", s, checker);
    // The scene's beads appear when the startup ends, among particles that flowed past the startup's:
    // they would overlap some, and the run would stop as unstable.
    if (s.texture().kind_case() != v1::Texture::KIND_NOT_SET &&
        !google::protobuf::util::MessageDifferencer::Equals(startup.texture(), s.texture()))
      checker.add("run.startup.texture",
                  "differs from texture: the texture's beads would appear inside particles when the startup "
                  "ends; a pipe with a texture needs no startup (its beads stop the free fall)");
  }
}

void check_measure(const v1::Scene& s, Checker& checker) {
  const v1::Measure& m = s.measure();
  checker.positive("measure.sample_interval", m.sample_interval(), "s");
  if (m.has_slabs()) {
    checker.check(m.slabs() >= 1 && m.slabs() <= kMaxSlabs, "measure.slabs", m.slabs(), "",
                  "must lie in [1, " + number(kMaxSlabs) + "]");
  } else {
    const double default_slabs = std::round(s.pipe().length() / s.particles().diameter());
    if (default_slabs > kMaxSlabs)
      checker.add("measure.slabs",
                  "is not given, and its default round(pipe.length / particles.diameter) = " +
                      approx(default_slabs) + " exceeds " + number(kMaxSlabs) + ": give measure.slabs");
  }
  checker.non_negative("measure.snapshot_interval", m.snapshot_interval(), "s");
  if (m.has_settle_time())
    checker.check(m.settle_time() >= 0 && !(m.settle_time() >= s.run().duration()), "measure.settle_time",
                  m.settle_time(), "s",
                  "must lie in [0, run.duration) = [0, " + with_unit(s.run().duration(), "s") + ")");
  checker.positive("measure.jam.speed", m.jam().speed(), "m/s");
  checker.positive("measure.jam.duration", m.jam().duration(), "s");
}
}  // namespace

std::vector<SceneProblem> find_problems(const v1::Scene& given, const v1::Scene& resolved) {
  Checker checker;
  check_values(given, "", checker);
  check_particles(given, resolved, checker);
  check_material(resolved.material(), checker);
  check_pipe(given, resolved, checker);
  check_texture(resolved.texture(), "texture", resolved, checker);
  check_run(resolved, checker);
  check_measure(resolved, checker);
  check_bodies(resolved, checker);
  return checker.take();
}

std::vector<SceneProblem> find_derived_problems(const v1::Scene& resolved, const dem::Derived& derived,
                                                double timestep) {
  Checker checker;
  const double dt = timestep;
  checker.check(dt <= derived.max_timestep, "run.timestep", dt, "s",
                "must be at most " + with_unit(derived.max_timestep, "s") +
                    ", the stable limit T_col(1 m/s) / " + number(limits::kMinStepsPerCollision) +
                    " of the stiffest contact type (T_col = " +
                    with_unit(derived.collision_time, "s") + ")");
  // Too many steps: named by the timestep (or its fraction) where the scene gives one, else by the duration.
  const v1::Run& run = resolved.run();
  const double steps = run.duration() / dt;
  const std::string too_many = "; at most " + number(kMaxSteps) + " steps are allowed";
  const std::string in_duration = approx(steps) + " steps in run.duration = " + with_unit(run.duration(), "s");
  if (run.has_timestep())
    checker.check(steps <= kMaxSteps, "run.timestep", dt, "s", "gives " + in_duration + too_many);
  else if (run.has_timestep_fraction())
    checker.check(steps <= kMaxSteps, "run.timestep_fraction", run.timestep_fraction(), "",
                  "gives a timestep of " + with_unit(dt, "s") + ", " + in_duration + too_many);
  else
    checker.check(steps <= kMaxSteps, "run.duration", run.duration(), "s",
                  "gives " + approx(steps) + " steps of " + with_unit(dt, "s") + too_many);
  const std::string at_least_a_step = "must be at least one timestep, " + with_unit(dt, "s");
  checker.check(resolved.measure().sample_interval() >= dt, "measure.sample_interval",
                resolved.measure().sample_interval(), "s", at_least_a_step);
  const double snapshots = resolved.measure().snapshot_interval();
  checker.check(snapshots == 0 || snapshots >= dt, "measure.snapshot_interval", snapshots, "s",
                "must be 0 (final state only) or " + at_least_a_step);
  auto check_beads = [&](const v1::Texture& texture, const std::string& prefix,
                         const dem::WallGeometry& wall) {
    if (selected_beads(texture) != nullptr && wall.beads.empty())
      checker.add(texture_path(prefix, texture) + ".wavelength",
                  "gives no beads in a pipe of length " + with_unit(resolved.pipe().length(), "m") +
                      "; it must allow at least one bead (rings: at most the pipe length)");
  };
  check_bodies_against_beads(resolved, derived.startup_steps > 0 ? derived.startup_wall : derived.wall,
                             checker);
  check_beads(resolved.texture(), "texture", derived.wall);
  if (resolved.run().has_startup())
    check_beads(resolved.run().startup().texture(), "run.startup.texture", derived.startup_wall);
  return checker.take();
}

}  // namespace pipeflow::scene
