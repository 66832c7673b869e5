#pragma once
// From a scene as the user wrote it to what the core runs: defaults, validation, dem::SceneSpec and
// the core's derived values.
#include "dem/scene_spec.h"
#include "dem/simulation.h"
#include "pipeflow/v1/scene.pb.h"
#include "scene/scene_error.h"

namespace pipeflow::scene {

struct PreparedScene {
  v1::Scene given;     // as read, after the overrides
  v1::Scene resolved;  // with every default applied, including run.timestep, measure.slabs, settle_time
  dem::SceneSpec spec;
  dem::Derived derived;
};

// Throws SceneError listing every problem, including what the core refuses (dem::ConfigError).
PreparedScene prepare_scene(const v1::Scene& given);
// A scene that prepare_scene resolved before (the server, at submission), run as it is: checked again
// as prepare_scene checks, its defaults not applied again.
PreparedScene prepare_resolved(const v1::Scene& given, const v1::Scene& resolved);

// The core's description of a validated scene with defaults applied (as in PreparedScene::resolved).
dem::SceneSpec to_spec(const v1::Scene& resolved);

// The nominal pipe diameter D of a scene with defaults applied: pipe.diameter or diameter_ratio * d.
double nominal_pipe_diameter(const v1::Scene& resolved);

// (pi D^2 L / 4) / (pi d^3 / 6): how many particle volumes the pipe holds.
double pipe_volume_in_particles(double pipe_diameter, double pipe_length, double particle_diameter);

// N = round(Vf * pipe volume / particle volume): the particles of a fill fraction (docs/physics.md §1).
std::size_t particles_for_fill_fraction(double fill_fraction, double pipe_diameter, double pipe_length,
                                        double particle_diameter);

}  // namespace pipeflow::scene
