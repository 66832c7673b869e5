#include "sweep.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <algorithm>
#include <charconv>
#include <limits>
#include <set>

#include "common/text_file.h"
#include "scene/scene_file.h"
#include "scene/scene_preparation.h"

namespace pipeflow::server {

namespace {
namespace pb = google::protobuf;
using scene::SceneProblem;

std::string describe(const std::vector<SceneProblem>& problems) {
  std::string text =
      problems.size() == 1 ? "bad sweep:" : "bad sweep (" + std::to_string(problems.size()) + " problems):";
  for (const SceneProblem& p : problems) text += "\n  " + p.field + ": " + p.message;
  return text;
}

// An axis with its values written out as --set takes them, and the axes linked to it.
struct Axis {
  std::string path;
  std::vector<std::string> values;
  std::vector<Axis> linked;
};

std::string axis_name(std::size_t index) { return "axes[" + std::to_string(index) + "]"; }

// The values of one axis, or the problems that make it unusable. A range is checked against
// max_points before it is written out, so that a typo in its count cannot exhaust memory. A linked
// axis may repeat a value (the same startup for several textures); an axis may not.
std::vector<std::string> axis_values(const v1::SweepAxis& axis, const std::string& name, std::size_t max_points,
                                     bool linked, std::vector<SceneProblem>& problems) {
  const int kinds = (axis.values_size() > 0) + (axis.text_values_size() > 0) + axis.has_range();
  if (kinds != 1) {
    problems.push_back({name, kinds == 0 ? "no values: give values, text_values or range"
                                         : "give only one of values, text_values and range"});
    return {};
  }
  std::vector<std::string> values;
  if (axis.has_range()) {
    const v1::IntegerRange& range = axis.range();
    if (range.count() == 0) {
      problems.push_back({name + ".range.count", "0: a range needs at least one value"});
      return {};
    }
    if (range.count() > max_points) {
      problems.push_back({name + ".range.count", std::to_string(range.count()) + " values: at most " +
                                                     std::to_string(max_points) + " points in one sweep"});
      return {};
    }
    if (range.first() > std::numeric_limits<std::uint64_t>::max() - (range.count() - 1)) {
      problems.push_back({name + ".range", std::to_string(range.count()) + " values from " +
                                               std::to_string(range.first()) + " pass 2^64 - 1"});
      return {};
    }
    for (std::uint64_t i = 0; i < range.count(); ++i) values.push_back(std::to_string(range.first() + i));
    return values;
  }
  for (double value : axis.values()) values.push_back(format_axis_value(value));
  for (const std::string& value : axis.text_values()) values.push_back(std::string(trim(value)));

  std::set<std::string> seen;
  for (const std::string& value : values)
    if (!linked && !seen.insert(value).second)
      problems.push_back({name, "the value " + value + " appears twice: each point would run twice"});
  return values;
}

// An axis and each of its values alone on the base scene, so that an unknown path or a value the field
// does not take is reported once per axis instead of once per point; `earlier` are the axes (and linked
// axes) before it, whose fields it may not set again.
Axis checked_axis(const v1::SweepAxis& given, const std::string& name, const v1::Scene& base, std::size_t max_points,
                  bool linked, const std::vector<std::string>& earlier, std::vector<SceneProblem>& problems) {
  Axis axis{std::string(trim(given.path())), axis_values(given, name, max_points, linked, problems), {}};
  if (axis.path.empty())
    problems.push_back({name + ".path", "empty: name a scene field, e.g. pipe.diameter_ratio"});
  for (const std::string& other : earlier) {
    // A path inside another would be overwritten by it, or overwrite it, depending on the order.
    const auto [shorter, longer] =
        std::minmax(other, axis.path, [](const auto& a, const auto& b) { return a.size() < b.size(); });
    if (longer == shorter || longer.starts_with(shorter + ".") || longer.starts_with(shorter + "["))
      problems.push_back({name + ".path", "\"" + axis.path + "\" and \"" + other +
                                              "\" of an earlier axis set the same field: one axis per field"});
  }
  if (!axis.path.empty()) {
    std::set<std::string> reported;  // an unknown path fails every value with the same message
    for (const std::string& value : axis.values) {
      v1::Scene scene = base;
      try {
        scene::apply_override(scene, axis.path + "=" + value);
      } catch (const scene::SceneError& e) {
        for (const SceneProblem& p : e.problems())
          if (const std::string message = p.field + ": " + p.message; reported.insert(message).second)
            problems.push_back({name, message});
      }
    }
  }
  return axis;
}

std::vector<Axis> checked_axes(const v1::Sweep& sweep, std::size_t max_points) {
  std::vector<SceneProblem> problems;
  std::vector<Axis> axes;
  std::vector<std::string> paths;
  for (int i = 0; i < sweep.axes_size(); ++i) {
    const v1::SweepAxis& given = sweep.axes(i);
    const std::string name = axis_name(i);
    Axis axis = checked_axis(given, name, sweep.base(), max_points, false, paths, problems);
    paths.push_back(axis.path);
    for (int j = 0; j < given.linked_size(); ++j) {
      const std::string linked_name = name + ".linked[" + std::to_string(j) + "]";
      if (given.linked(j).linked_size() > 0)
        problems.push_back({linked_name + ".linked", "a linked axis has no linked axes of its own"});
      Axis linked = checked_axis(given.linked(j), linked_name, sweep.base(), max_points, true, paths, problems);
      if (linked.values.size() != axis.values.size())
        problems.push_back({linked_name, std::to_string(linked.values.size()) + " values: give one per value of " +
                                             name + ", " + std::to_string(axis.values.size())});
      paths.push_back(linked.path);
      axis.linked.push_back(std::move(linked));
    }
    axes.push_back(std::move(axis));
  }
  if (!problems.empty()) throw SweepError(std::move(problems));
  return axes;
}

std::string whole_number(double value) {
  char text[400];  // DBL_MAX has 309 digits
  const auto result = std::to_chars(text, text + sizeof text, value, std::chars_format::fixed, 0);
  return std::string(text, result.ptr);
}

std::string point_name(std::size_t index, const std::vector<v1::AxisValue>& values) {
  std::string name = "point " + std::to_string(index) + " (";
  for (std::size_t i = 0; i < values.size(); ++i)
    name += (i ? ", " : "") + values[i].path() + "=" + values[i].value();
  return name + ")";
}

// Drops every present but empty singular sub-message: in a scene it means what an absent one does.
void drop_empty_messages(pb::Message& message) {
  const pb::Reflection& reflection = *message.GetReflection();
  std::vector<const pb::FieldDescriptor*> fields;
  reflection.ListFields(message, &fields);
  for (const pb::FieldDescriptor* field : fields) {
    if (field->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE) continue;
    if (field->is_repeated()) {
      for (int i = 0; i < reflection.FieldSize(message, field); ++i)
        drop_empty_messages(*reflection.MutableRepeatedMessage(&message, field, i));
      continue;
    }
    pb::Message& child = *reflection.MutableMessage(&message, field);
    drop_empty_messages(child);
    if (child.ByteSizeLong() == 0) reflection.ClearField(&message, field);
  }
}
}  // namespace

SweepError::SweepError(std::vector<SceneProblem> problems)
    : std::runtime_error(describe(problems)), problems_(std::move(problems)) {}

SweepTooLargeError::SweepTooLargeError(double points, std::size_t max_points)
    : SweepError({{"axes", whole_number(points) + " points: at most " + std::to_string(max_points) +
                               " in one sweep"}}) {}

// Parse errors come as SceneError from the shared reader; they are sweep problems here.
v1::Sweep parse_sweep(const std::string& content, const std::string& origin, bool json) {
  v1::Sweep sweep;
  try {
    scene::parse_message(content, origin, json, "sweep", sweep);
  } catch (const scene::SceneError& e) {
    throw SweepError(e.problems());
  }
  return sweep;
}

v1::Sweep read_sweep_file(const std::filesystem::path& path) {
  v1::Sweep sweep;
  try {
    scene::read_message_file(path, "sweep", sweep);
  } catch (const scene::SceneError& e) {
    throw SweepError(e.problems());
  }
  return sweep;
}

std::vector<SweepPoint> expand_sweep(const v1::Sweep& sweep, std::size_t max_points) {
  const std::vector<Axis> axes = checked_axes(sweep, max_points);
  double points = 1;  // a double cannot overflow here; the count is exact below max_points
  for (const Axis& axis : axes) points *= static_cast<double>(axis.values.size());
  if (points > static_cast<double>(max_points)) throw SweepTooLargeError(points, max_points);

  std::vector<SceneProblem> problems;
  std::vector<SweepPoint> expanded(static_cast<std::size_t>(points));
  for (std::size_t index = 0; index < expanded.size(); ++index) {
    SweepPoint& point = expanded[index];
    point.index = index;
    point.values.resize(axes.size());
    // The index in mixed radix, the last axis the fastest digit.
    std::vector<std::size_t> digits(axes.size());
    std::size_t rest = index;
    for (std::size_t a = axes.size(); a-- > 0;) {
      digits[a] = rest % axes[a].values.size();
      rest /= axes[a].values.size();
      point.values[a].set_path(axes[a].path);
      point.values[a].set_value(axes[a].values[digits[a]]);
    }
    const std::string name = point_name(index, point.values);
    try {
      point.scene = sweep.base();
      for (std::size_t a = 0; a < axes.size(); ++a) {
        scene::apply_override(point.scene, axes[a].path + "=" + axes[a].values[digits[a]]);
        for (const Axis& linked : axes[a].linked)
          scene::apply_override(point.scene, linked.path + "=" + linked.values[digits[a]]);
      }
      point.resolved = scene::prepare_scene(point.scene).resolved;
    } catch (const scene::SceneError& e) {
      for (const SceneProblem& p : e.problems()) problems.push_back({name + ": " + p.field, p.message});
    }
  }
  if (!problems.empty()) throw SweepError(std::move(problems));
  return expanded;
}

std::string format_axis_value(double value) {
  char text[32];
  const auto result = std::to_chars(text, text + sizeof text, value);
  return std::string(text, result.ptr);
}

std::uint64_t canonical_scene_hash(const v1::Scene& resolved, std::string_view code_version) {
  v1::Scene canonical = resolved;
  drop_empty_messages(canonical);
  std::string bytes;
  {
    pb::io::StringOutputStream output(&bytes);
    pb::io::CodedOutputStream coded(&output);
    coded.SetSerializationDeterministic(true);  // the same message, the same bytes, in every process
    canonical.SerializeToCodedStream(&coded);
  }
  // The length prefix keeps ("ab", scene) and ("a", "b" + scene) apart.
  const std::string version = std::to_string(code_version.size()) + ":" + std::string(code_version);
  return fnv1a64(bytes, fnv1a64(version));
}

}  // namespace pipeflow::server
