// Every example scene is valid, and the collision example does what its comments say.
#include <gtest/gtest.h>

#include "local_run.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"
#include "scene/scene_file.h"
#include "support/test_support.h"

namespace pipeflow::worker {
namespace {

TEST(Examples, AreValidScenesWithShortVersions) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(PIPEFLOW_EXAMPLES_DIR)) {
    const std::filesystem::path path = entry.path();
    if (path.extension() != ".scene") continue;
    ++scenes;
    SCOPED_TRACE(path.string());
    const scene::PreparedScene scene = scene::prepare_scene(scene::read_scene_file(path));
    const std::string name = path.stem().string();
    const bool is_short = name.ends_with("-short");
    if (name == "collision") continue;
    EXPECT_TRUE(is_short || std::filesystem::exists(path.parent_path() / (name + "-short.scene")));
    // The paper's length (or a whole number of 23 mm wavelengths near it), or a short pipe.
    if (is_short)
      EXPECT_LE(scene.spec.pipe_length, 0.1);
    else
      EXPECT_NEAR(scene.spec.pipe_length, 1.0, 0.012);
    EXPECT_TRUE(scene.derived.wall.periodic);  // no texture seam at z = 0
  }
  EXPECT_EQ(scenes, 17);  // every scene in examples/ was read
}

TEST(Examples, CollisionLosesThreeQuartersOfItsEnergy) {
  // Impact at 1 m/s, where e = 0.5 by the calibration of A_n: 1 - e^2 of the energy goes.
  testing::ScratchDir dir;
  LocalRunOptions options;
  options.output = dir / "collision.h5";
  run_local(scene::prepare_scene(scene::read_scene_file(std::filesystem::path(PIPEFLOW_EXAMPLES_DIR) / "collision.scene")),
            options);
  const std::vector<double> energy =
      runfile::RunFile(options.output).read(runfile::observable(runfile::kKineticEnergyTranslational).value()).values;
  EXPECT_NEAR(energy.back() / energy.front(), 0.25, 0.25 * 0.01);
}

}  // namespace
}  // namespace pipeflow::worker
