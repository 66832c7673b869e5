#pragma once
// Reading a scene from a file (protobuf text format or JSON) and overriding single fields by path.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pipeflow/v1/scene.pb.h"
#include "scene/scene_error.h"

namespace pipeflow::scene {

// Reads a message (a scene, a sweep) in protobuf text format (with # comments) or JSON: JSON when the
// name ends in .json or the first non-blank character is '{'. Unknown fields and syntax errors throw
// SceneError naming the line (text format) or the field (JSON); `kind` ("scene", "sweep") names what
// was expected.
void read_message_file(const std::filesystem::path& path, std::string_view kind, google::protobuf::Message& message);
// Whether a message's content is JSON by its first non-blank character, '{'.
bool looks_like_json(std::string_view content);
// The same for a message held in memory; `origin` names it in messages.
void parse_message(const std::string& content, const std::string& origin, bool json, std::string_view kind,
                   google::protobuf::Message& message);

v1::Scene read_scene_file(const std::filesystem::path& path);
v1::Scene parse_scene(const std::string& content, const std::string& origin, bool json);

// "A, B, C": the names of an enum's values, for messages.
std::string value_names(const google::protobuf::EnumDescriptor& type);

// The scene in text format, each explicit body on one line.
std::string print_scene(const v1::Scene& scene);
// The scene in protobuf's JSON mapping, with the field names of the text format (parse_scene reads it).
std::string print_scene_json(const v1::Scene& scene);

// Applies one "path=value" override, e.g. "pipe.diameter_ratio=4", "texture.helix.wavelength=0.025"
// (creates the sub-message, selecting that texture), "material.friction_cap=SPRING" (enum by name),
// "particles.bodies[1].velocity.z=-2" (an index equal to the count appends a body). A message field
// takes a text-format value: "run.startup={duration: 0.3 texture {helix {wavelength: 0.025}}}", and
// "run.startup={}" removes it.
// Throws SceneError naming the path when it or the value is not valid.
void apply_override(v1::Scene& scene, std::string_view assignment);

// Applies the overrides in order, so that shortening a run takes one: a run.duration set shorter than
// the scene's, before which the scene's run.startup.duration or measure.settle_time no longer fit, scales
// each of them that no override sets with the run (each phase keeps its share of it). They are set in
// the scene, which then holds what runs (and what is stored and hashed); returns a note for each.
std::vector<std::string> apply_overrides(v1::Scene& scene, const std::vector<std::string>& assignments);

}  // namespace pipeflow::scene
