#include "scene/scene_file.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/text_file.h"

namespace pipeflow::scene {

namespace {
namespace pb = google::protobuf;

// Turns the text-format parser's errors into problems named "origin:line:column".
class ProblemCollector : public pb::io::ErrorCollector {
 public:
  explicit ProblemCollector(std::string origin) : origin_(std::move(origin)) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    // The parser counts lines and columns from 0; line -1 means the error has no position.
    const std::string where =
        line < 0 ? origin_ : origin_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1);
    problems_.push_back({where, message});
  }
  std::vector<SceneProblem> take() { return std::move(problems_); }

 private:
  std::string origin_;
  std::vector<SceneProblem> problems_;
};

bool looks_like_json(const std::string& content) {
  for (char c : content)
    if (!std::isspace(static_cast<unsigned char>(c))) return c == '{';
  return false;
}

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw SceneError(field, message);
}

std::string field_names(const pb::Descriptor& type) {
  std::string names;
  for (int i = 0; i < type.field_count(); ++i) names += (i ? ", " : "") + type.field(i)->name();
  return names;
}

std::string describe_type(const pb::FieldDescriptor& field) {
  if (const pb::EnumDescriptor* type = field.enum_type())
    return type->name() + " (one of " + value_names(*type) + ")";
  if (field.message_type() != nullptr) return field.message_type()->name() + " (write {field: value ...})";
  return field.type_name() + std::string(" value");
}

// Prints a message on one line (a state holds thousands of bodies).
class SingleLinePrinter : public pb::TextFormat::MessagePrinter {
 public:
  void Print(const pb::Message& message, bool, pb::TextFormat::BaseTextGenerator* generator) const override {
    pb::TextFormat::Printer printer;
    printer.SetSingleLineMode(true);
    std::string line;
    printer.PrintToString(message, &line);
    generator->PrintString(line);
  }
};

// One step of an override path: a field name with an optional [index] for a repeated field.
struct PathStep {
  std::string name;
  std::optional<int> index;
};

PathStep parse_step(std::string_view text, const std::string& path) {
  const auto open = text.find('[');
  if (open == std::string_view::npos) return {std::string(text), std::nullopt};
  const std::string_view digits = text.substr(open + 1, text.size() - open - 2);
  if (text.back() != ']' || digits.empty() ||
      digits.find_first_not_of("0123456789") != std::string_view::npos || digits.size() > 9)
    fail(path, "bad index in \"" + std::string(text) + "\": write name[0], name[1], ...");
  return {std::string(text.substr(0, open)), std::stoi(std::string(digits))};
}

// The message that `step` names inside `parent`, created if absent (for a repeated field, the element
// at the index, appended when the index equals the current count).
pb::Message& sub_message(pb::Message& parent, const pb::FieldDescriptor& field, const PathStep& step,
                         const std::string& path) {
  const pb::Reflection& reflection = *parent.GetReflection();
  if (!field.is_repeated()) return *reflection.MutableMessage(&parent, &field);
  const int count = reflection.FieldSize(parent, &field);
  if (*step.index < count) return *reflection.MutableRepeatedMessage(&parent, &field, *step.index);
  if (*step.index == count) return *reflection.AddMessage(&parent, &field);
  fail(path, field.name() + " has " + std::to_string(count) + " entries: the index must be at most " +
                 std::to_string(count) + " (which appends one)");
}
}  // namespace

void parse_message(const std::string& content, const std::string& origin, bool json, std::string_view kind,
                   pb::Message& message) {
  if (json) {
    pb::util::JsonParseOptions options;
    options.ignore_unknown_fields = false;
    const auto status = pb::util::JsonStringToMessage(content, &message, options);
    if (!status.ok())
      fail(origin, "not a valid JSON " + std::string(kind) + ": " + std::string(status.message()));
    return;
  }
  ProblemCollector problems(origin);
  pb::TextFormat::Parser parser;
  parser.RecordErrorsTo(&problems);
  if (!parser.ParseFromString(content, &message)) throw SceneError(problems.take());
}

void read_message_file(const std::filesystem::path& path, std::string_view kind, pb::Message& message) {
  const std::string file = std::string(kind) + " file";
  if (std::filesystem::is_directory(path)) fail(path.string(), "is a directory, not a " + file);
  const std::optional<std::string> content = read_file(path);
  if (!content) fail(path.string(), "cannot read the " + file);
  const std::string& text = *content;
  parse_message(text, path.string(), path.extension() == ".json" || looks_like_json(text), kind, message);
}

v1::Scene parse_scene(const std::string& content, const std::string& origin, bool json) {
  v1::Scene scene;
  parse_message(content, origin, json, "scene", scene);
  return scene;
}

v1::Scene read_scene_file(const std::filesystem::path& path) {
  v1::Scene scene;
  read_message_file(path, "scene", scene);
  return scene;
}

std::string value_names(const pb::EnumDescriptor& type) {
  std::string names;
  for (int i = 0; i < type.value_count(); ++i) names += (i ? ", " : "") + type.value(i)->name();
  return names;
}

std::string print_scene(const v1::Scene& scene) {
  pb::TextFormat::Printer printer;
  printer.RegisterMessagePrinter(v1::Body::descriptor(), new SingleLinePrinter);  // the printer owns it
  std::string text;
  printer.PrintToString(scene, &text);
  return text;
}

void apply_override(v1::Scene& scene, std::string_view assignment) {
  const auto equals = assignment.find('=');
  if (equals == std::string_view::npos) fail(std::string(assignment), "an override is written path=value");
  const std::string path(trim(assignment.substr(0, equals)));
  const std::string value(trim(assignment.substr(equals + 1)));

  pb::Message* message = &scene;
  std::string_view rest = path;
  while (true) {
    const auto dot = rest.find('.');
    const PathStep step = parse_step(rest.substr(0, dot), path);
    const pb::Descriptor& type = *message->GetDescriptor();
    const pb::FieldDescriptor* field = type.FindFieldByName(step.name);
    if (field == nullptr)
      fail(path, "unknown field \"" + step.name + "\" in " + type.name() +
                     " (its fields: " + field_names(type) + ")");
    if (field->is_repeated() != step.index.has_value())
      fail(path, field->is_repeated() ? step.name + " is a list: name an entry, " + step.name + "[0]"
                                      : step.name + " is not a list: it takes no [index]");
    if (dot == std::string_view::npos) {
      if (field->is_repeated()) fail(path, "set the fields of one entry, e.g. " + path + ".position.x");
      ProblemCollector problems(path);
      pb::TextFormat::Parser parser;
      parser.RecordErrorsTo(&problems);
      message->GetReflection()->ClearField(message, field);
      if (!parser.ParseFieldValueFromString(value, field, message)) {
        const std::vector<SceneProblem> details = problems.take();
        fail(path, "\"" + value + "\" is not a valid " + describe_type(*field) +
                       (details.empty() ? "" : " (" + details.front().message + ")"));
      }
      // "{}" removes a message: an empty one would still count as given (an empty run.startup).
      const pb::Reflection& reflection = *message->GetReflection();
      if (field->cpp_type() == pb::FieldDescriptor::CPPTYPE_MESSAGE &&
          reflection.GetMessage(*message, field).ByteSizeLong() == 0)
        reflection.ClearField(message, field);
      return;
    }
    if (field->cpp_type() != pb::FieldDescriptor::CPPTYPE_MESSAGE)
      fail(path, step.name + " is a " + std::string(field->type_name()) + ", not a message with fields");
    message = &sub_message(*message, *field, step, path);
    rest.remove_prefix(dot + 1);
  }
}

}  // namespace pipeflow::scene
