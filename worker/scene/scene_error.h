#pragma once
// A bad scene: every problem found, each naming the field, its value and what is allowed. The worker
// exits with status 2 on it.
#include <stdexcept>
#include <string>
#include <vector>

namespace pipeflow::scene {

struct SceneProblem {
  std::string field;    // path in the scene, e.g. "particles.diameter"; a file name for parse errors
  std::string message;  // the value and what is allowed
};

class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<SceneProblem> problems);
  SceneError(std::string field, std::string message);
  const std::vector<SceneProblem>& problems() const { return problems_; }

 private:
  std::vector<SceneProblem> problems_;
};

}  // namespace pipeflow::scene
