#pragma once
// The paper's laws fitted to the rows of a stored study (GetStudyRequest.fit): which rows each law
// takes, how their means and standard errors become the fit's points, and the paper's values beside.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fits.h"
#include "pipeflow/v1/service.pb.h"

namespace pipeflow::server {

// One row of a study with what the fits need from its scene and its runs.
struct StudyPoint {
  const v1::StudyRow* row = nullptr;
  std::string label;                       // its non-seed values, "pipe.diameter_ratio=4"
  double pipe_diameter = 0;                // D, m (nominal: before a texture widens it)
  bool smooth = true;                      // no texture
  std::optional<double> helix_wavelength;  // lambda, m, with a helix
  std::string texture = "smooth";          // "helix", "rings", "random", "line"
  std::optional<double> texture_wavelength;  // lambda, m, of any texture
  double fill_fraction = 0;                // Vf; 0 when the scene gives a count or bodies
  double run_duration = 0;                 // s, run.duration: how long a run that never jams ran
  fits::Grains grains;
  std::vector<std::optional<double>> jam_times;  // of its succeeded runs; empty optional: never jammed
  std::vector<double> flux_z0_samples;  // mdot(t, z = 0) after the settle time, its runs pooled (LOGNORMAL)
};

// The row's scene (any of its runs: they differ in the seed only) with every default applied.
StudyPoint describe_point(const v1::StudyRow& row, const v1::Scene& resolved);

// Throws fits::FitError saying why the rows do not allow the fit (too few, no smooth reference, ...).
std::vector<v1::FitResult> fit_study(v1::StudyFit fit, std::span<const StudyPoint> points);

}  // namespace pipeflow::server
