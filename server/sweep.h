#pragma once
// Sweeps (pipeflow.v1.Sweep): reading a sweep file, expanding its axes into one validated scene per
// point, and the canonical hash by which the service recognises a scene it has already run.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/fnv1a.h"
#include "pipeflow/v1/service.pb.h"
#include "scene/scene_error.h"

namespace pipeflow::server {

// A sweep larger than this is refused unless the caller allows more: each point becomes a job.
inline constexpr std::size_t kDefaultMaxSweepPoints = 100'000;

// A bad sweep: every problem found. A problem of the sweep itself names the axis ("axes[1]"); one of an
// expanded scene names the point and its values, "point 3 (pipe.diameter_ratio=4, seed=2):
// particles.fill_fraction", so that the user sees which combination fails.
class SweepError : public std::runtime_error {
 public:
  explicit SweepError(std::vector<scene::SceneProblem> problems);
  const std::vector<scene::SceneProblem>& problems() const { return problems_; }

 private:
  std::vector<scene::SceneProblem> problems_;
};

// More points than allowed (the service answers RESOURCE_EXHAUSTED rather than INVALID_ARGUMENT).
class SweepTooLargeError : public SweepError {
 public:
  SweepTooLargeError(double points, std::size_t max_points);
};

// One point of an expanded sweep.
struct SweepPoint {
  std::size_t index = 0;              // 0, 1, ...: the first axis varies slowest
  std::vector<v1::AxisValue> values;  // this point's value of each axis, in the order of the axes
  v1::Scene scene;                    // the base scene with those values applied
  v1::Scene resolved;                 // with every default applied (prepare_scene)
};

// Reads a sweep in protobuf text format (with # comments) or JSON, chosen as for scene files. Syntax
// errors and unknown fields throw SweepError naming the line (text) or the file (JSON).
v1::Sweep read_sweep_file(const std::filesystem::path& path);
// The same for a sweep held in memory; `origin` names it in messages.
v1::Sweep parse_sweep(const std::string& content, const std::string& origin, bool json);

// Every point of the sweep, validated. Throws SweepError listing every problem of the axes (an empty
// or ambiguous axis, a repeated value, an unknown path, a value the field does not take, two axes on
// one path or one inside the other), or, with the axes sound, SweepTooLargeError beyond max_points,
// or else every problem of every point's scene.
std::vector<SweepPoint> expand_sweep(const v1::Sweep& sweep, std::size_t max_points = kDefaultMaxSweepPoints);

// A value as an axis applies it: numbers in their shortest exact form ("4", "0.025", "1e-05").
std::string format_axis_value(double value);

using pipeflow::fnv1a64;
using pipeflow::kFnv1aOffsetBasis;

// The identity of a run: FNV-1a 64 of the code version (length-prefixed) followed by the deterministic
// serialization of `resolved` (a scene with every default applied, as PreparedScene::resolved), with
// present but empty sub-messages dropped ("texture {}" is the smooth wall an absent texture is). The
// same scene written differently (field order, defaults given or left out, text or JSON) hashes alike;
// another code version hashes differently. 64 bits: a collision among a million scenes has odds of
// about 3e-8. Stable for one protobuf version, whose upgrade gives a new code identity (which covers
// the protobuf version, README "Results that know their code").
std::uint64_t canonical_scene_hash(const v1::Scene& resolved, std::string_view code_version);

}  // namespace pipeflow::server
