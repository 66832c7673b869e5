// libFuzzer target: a scene file as the worker reads it, with --set overrides, then validated and
// derived as a run would be. Input: any number of leading lines "--set path=value", then the scene in
// text format or JSON (JSON when its first non-blank character is '{').
//
// A refusal (SceneError, the core's ConfigError) is the expected answer to a bad input; anything else
// that escapes (another exception, a crash, a sanitizer report) is a bug. A scene that parses must
// also print and parse back to the same text.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "dem/errors.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace {

using namespace pipeflow;

void check_round_trip(const v1::Scene& scene) {
  const std::string printed = scene::print_scene(scene);
  if (scene::print_scene(scene::parse_scene(printed, "printed", false)) != printed) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  constexpr std::string_view kSet = "--set ";
  std::vector<std::string> overrides;
  while (input.substr(0, kSet.size()) == kSet) {
    const std::size_t end = std::min(input.find('\n'), input.size());
    overrides.emplace_back(input.substr(kSet.size(), end - kSet.size()));
    input.remove_prefix(std::min(end + 1, input.size()));
  }
  try {
    const std::string content(input);
    v1::Scene scene = scene::parse_scene(content, "fuzz", scene::looks_like_json(content));
    check_round_trip(scene);
    for (const std::string& assignment : overrides) scene::apply_override(scene, assignment);
    scene::prepare_scene(scene);
  } catch (const scene::SceneError&) {
  } catch (const dem::ConfigError&) {
  }
  return 0;
}
