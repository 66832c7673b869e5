#include "scene/scene_error.h"

namespace pipeflow::scene {

namespace {
std::string describe(const std::vector<SceneProblem>& problems) {
  std::string text =
      problems.size() == 1 ? "bad scene:" : "bad scene (" + std::to_string(problems.size()) + " problems):";
  for (const SceneProblem& p : problems) text += "\n  " + p.field + ": " + p.message;
  return text;
}
}  // namespace

SceneError::SceneError(std::vector<SceneProblem> problems)
    : std::runtime_error(describe(problems)), problems_(std::move(problems)) {}

SceneError::SceneError(std::string field, std::string message)
    : SceneError(std::vector<SceneProblem>{{std::move(field), std::move(message)}}) {}

}  // namespace pipeflow::scene
