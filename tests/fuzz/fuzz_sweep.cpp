// libFuzzer target: a sweep file as the server reads it (text format or JSON), expanded into its
// validated points (at most 64, so that an input runs in milliseconds), each hashed as the service
// recognises a scene it has run.
//
// A refusal (SweepError, SceneError) is the expected answer to a bad input; anything else that
// escapes (another exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scene/scene_file.h"
#include "sweep.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pipeflow;
  const std::string content(reinterpret_cast<const char*>(data), size);
  try {
    const v1::Sweep sweep = server::parse_sweep(content, "fuzz", scene::looks_like_json(content));
    for (const server::SweepPoint& point : server::expand_sweep(sweep, 64))
      server::canonical_scene_hash(point.resolved, "fuzz");
  } catch (const server::SweepError&) {
  } catch (const scene::SceneError&) {
  }
  return 0;
}
