#pragma once
// Saving a run's state as a scene: the scene with defaults applied, its particles replaced by explicit
// bodies at their current positions, velocities and spins, and its startup dropped (it is over). A
// later run continues from it (the tangential spring history of the contacts is not kept): a start for
// other runs, not a checkpoint (runfile/checkpoint.h continues a run exactly).
#include <filesystem>
#include <string>

#include "dem/simulation.h"
#include "pipeflow/v1/scene.pb.h"

namespace pipeflow::worker {

// Writes the state scene in text format, with a header naming where the state comes from; the file
// appears only once complete.
void save_state_scene(const std::filesystem::path& path, const v1::Scene& resolved, const dem::Simulation& sim,
                const std::string& origin);

}  // namespace pipeflow::worker
