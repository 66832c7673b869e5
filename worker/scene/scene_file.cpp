#include "scene/scene_file.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>
#include <google/protobuf/text_format.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/six_digits.h"
#include "common/text_file.h"

namespace pipeflow::scene {

namespace {
namespace pb = google::protobuf;

std::string describe_type(const pb::FieldDescriptor& field) {
  if (const pb::EnumDescriptor* type = field.enum_type())
    return type->name() + " (one of " + value_names(*type) + ")";
  if (field.message_type() != nullptr) return field.message_type()->name() + " (write {field: value ...})";
  return field.type_name() + std::string(" value");
}

// The field a text-format parser error lies at, found by reading the tokens up to it.
struct FieldAt {
  std::string path;  // e.g. "particles.bodies[1].position.x", or "" when the error is at no field
  const pb::FieldDescriptor* field = nullptr;  // null for a field the message does not have
};

class SilentCollector : public pb::io::ErrorCollector {
  void AddError(int, pb::io::ColumnNumber, const std::string&) override {}
};

// Reads tokens as the text-format parser does.
void read_as_the_parser(pb::io::Tokenizer& tokens) {
  tokens.set_comment_style(pb::io::Tokenizer::SH_COMMENT_STYLE);
  tokens.set_require_space_after_number(false);
  tokens.set_allow_multiline_strings(true);
}

// The field whose name or value starts at (line, column), counted from 0 like the parser's errors: the
// parser reports a bad value by its position only.
FieldAt field_at(const std::string& content, const pb::Descriptor& root, int line, int column) {
  struct Frame {
    const pb::Descriptor* type;  // null inside a field the message does not have
    std::string path;            // "" or "particles.bodies[1]."
    std::map<std::string, int> entries;  // entries of each repeated field so far
    bool in_list = false;                 // inside "name: [a, b]", where a comma precedes a value
  };
  std::vector<Frame> frames{{&root, "", {}, false}};
  pb::io::ArrayInputStream input(content.data(), static_cast<int>(content.size()));
  SilentCollector silent;
  pb::io::Tokenizer tokens(&input, &silent);
  read_as_the_parser(tokens);

  auto at_error = [&](const pb::io::Tokenizer::Token& t) { return t.line == line && t.column == column; };
  auto past_error = [&](const pb::io::Tokenizer::Token& t) {
    return t.line > line || (t.line == line && t.column > column);
  };
  pb::io::Tokenizer::Token previous = tokens.current();  // TYPE_START
  FieldAt current;            // the last field named in the innermost frame
  bool expect_value = false;  // after "name:", before its value
  bool after_name = false;    // the value just read was a name (an enum's): the parser reports it at
                              // the next token, as it does an unknown field
  while (tokens.Next()) {
    const pb::io::Tokenizer::Token& token = tokens.current();
    const bool opens = token.text == "{" || token.text == "<";
    if (previous.type == pb::io::Tokenizer::TYPE_IDENTIFIER && (token.text == ":" || opens)) {
      const Frame& frame = frames.back();
      current.path = frame.path + previous.text;
      current.field = frame.type ? frame.type->FindFieldByName(previous.text) : nullptr;
      if (at_error(previous) || at_error(token)) return current;
    }
    if (past_error(token)) break;
    if (after_name && at_error(token)) return current;
    after_name = false;
    if (expect_value && token.text != ":") {
      if (at_error(token)) return current;
      after_name = token.type == pb::io::Tokenizer::TYPE_IDENTIFIER;
      expect_value = token.text == "-";  // the number after a sign is the value too
    }
    if (token.text == ":" || token.text == "[" || (token.text == "," && frames.back().in_list)) {
      expect_value = true;
      if (token.text == "[") frames.back().in_list = true;
    } else if (token.text == "]") {
      frames.back().in_list = false;
    } else if (opens) {
      Frame inner{nullptr, current.path, {}, false};
      if (current.field != nullptr) {
        if (current.field->is_repeated()) {
          const int entry = frames.back().entries[current.field->name()]++;
          inner.path.append("[").append(std::to_string(entry)).append("]");
        }
        inner.type = current.field->message_type();
      }
      inner.path += ".";
      frames.push_back(std::move(inner));
      expect_value = false;
    } else if ((token.text == "}" || token.text == ">") && frames.size() > 1) {
      frames.pop_back();
    }
    previous = token;
  }
  return {};
}

// Turns the text-format parser's errors into problems named by the field they lie at, with
// "origin:line:column" in the message (by the position alone where they lie at no field).
class ProblemCollector : public pb::io::ErrorCollector {
 public:
  // Without the content (an override's value, named by its path already), by the position alone.
  explicit ProblemCollector(std::string origin) : origin_(std::move(origin)) {}
  ProblemCollector(std::string origin, const std::string& content, const pb::Descriptor& type)
      : origin_(std::move(origin)), content_(&content), type_(&type) {}
  void AddError(int line, pb::io::ColumnNumber column, const std::string& message) override {
    // The parser counts lines and columns from 0; line -1 means the error has no position.
    errors_.push_back({line, column, message});
    if (line < 0) {
      problems_.push_back({origin_, message});
      return;
    }
    const std::string where = origin_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1);
    const FieldAt at = content_ ? field_at(*content_, *type_, line, column) : FieldAt{};
    if (at.path.empty())
      problems_.push_back({where, message});
    else
      problems_.push_back({at.path, where + ": " + message +
                                        (at.field ? " (takes a " + describe_type(*at.field) + ")" : "")});
  }
  std::vector<SceneProblem> take() { return std::move(problems_); }

  struct Position {
    int line;  // from 0; -1: none
    int column;
    std::string message;
  };
  // Every error reported, as the parser gave it.
  const std::vector<Position>& errors() const { return errors_; }

 private:
  std::string origin_;
  const std::string* content_ = nullptr;
  const pb::Descriptor* type_ = nullptr;
  std::vector<SceneProblem> problems_;
  std::vector<Position> errors_;
};

// The syntax errors listed from one file at most: past them a file is more likely not a scene at all.
constexpr std::size_t kMostSyntaxErrors = 20;

// The tokens of a text-format message, as the parser reads them.
std::vector<pb::io::Tokenizer::Token> tokens_of(const std::string& content) {
  pb::io::ArrayInputStream input(content.data(), static_cast<int>(content.size()));
  SilentCollector silent;
  pb::io::Tokenizer tokenizer(&input, &silent);
  read_as_the_parser(tokenizer);
  std::vector<pb::io::Tokenizer::Token> tokens;
  while (tokenizer.Next()) tokens.push_back(tokenizer.current());
  return tokens;
}

bool opens_block(const std::string& token) { return token == "{" || token == "<" || token == "["; }
bool closes_block(const std::string& token) { return token == "}" || token == ">" || token == "]"; }

// The line that caused an error: the error's own, except for an unknown field or enum value, which the
// parser reports at the token after the name (perhaps on the next line).
int culprit_line(const std::vector<pb::io::Tokenizer::Token>& tokens, const ProblemCollector::Position& error) {
  const bool reported_after = error.message.find("has no field named") != std::string::npos ||
                              error.message.starts_with("Unknown enumeration value");
  if (!reported_after) return error.line;
  int line = error.line;
  for (const auto& token : tokens) {
    if (token.line > error.line || (token.line == error.line && token.column >= error.column)) break;
    line = token.line;
  }
  return line;
}

// `content` with line `line` left out so that the parser can go on past it, every line kept in its
// place for the positions of later errors: the line blanked when its brackets balance; with the rest of
// its block when it opens one; down to its surplus closing brackets when it closes more than it opens.
// `tokens` are content's (tokens_of).
std::string without_line(const std::string& content, const std::vector<pb::io::Tokenizer::Token>& tokens,
                         int line) {
  int balance = 0;
  std::string closings;
  for (const auto& token : tokens) {
    if (token.line != line) continue;
    if (opens_block(token.text)) ++balance;
    if (closes_block(token.text) && --balance < 0) {
      closings += token.text;
      balance = 0;
    }
  }
  int last_line = line;  // blanked through
  if (balance > 0) {
    int depth = 0;
    for (const auto& token : tokens) {
      if (token.line < line) continue;
      depth += opens_block(token.text) ? 1 : closes_block(token.text) ? -1 : 0;
      last_line = token.line;
      if (depth == 0 && token.line > line) break;
    }
  }
  std::string result = content;
  int current = 0;
  std::optional<std::size_t> line_start;
  for (std::size_t i = 0; i < result.size(); ++i) {
    if (result[i] == '\n') {
      ++current;
    } else if (current >= line && current <= last_line) {
      if (!line_start) line_start = i;
      result[i] = ' ';
    }
  }
  // The surplus closings at the start of the blanked line, which holds them at least.
  if (line_start) result.replace(*line_start, closings.size(), closings);
  return result;
}

// The text-format parser stops at the first error: parses again with each erring line left out, to
// report every syntax error of the file (up to kMostSyntaxErrors), each with its line. Throws
// SceneError with them all when there is one.
void parse_text_listing_every_error(const std::string& content, const std::string& origin, pb::Message& message) {
  std::vector<SceneProblem> problems;
  std::string text = content;
  std::optional<ProblemCollector::Position> last;
  while (true) {
    ProblemCollector collector(origin, text, *message.GetDescriptor());
    pb::TextFormat::Parser parser;
    parser.RecordErrorsTo(&collector);
    // Once one parse failed the call throws, whatever the later parses leave in `message`.
    if (parser.ParseFromString(text, &message)) break;
    const auto& errors = collector.errors();
    if (errors.empty() && problems.empty()) problems.push_back({origin, "does not parse"});
    // An error where the last one was: leaving out lines does not get the parser past it.
    if (errors.empty() || (last && errors.front().line == last->line && errors.front().column == last->column))
      break;
    if (problems.size() == kMostSyntaxErrors) {
      problems.push_back({origin, "more syntax errors after line " + std::to_string(last->line + 1) +
                                      ", not listed: only the first " + std::to_string(kMostSyntaxErrors) + " are"});
      break;
    }
    for (SceneProblem& problem : collector.take()) problems.push_back(std::move(problem));
    last = errors.front();
    if (last->line < 0) break;
    const std::vector<pb::io::Tokenizer::Token> tokens = tokens_of(text);
    text = without_line(text, tokens, culprit_line(tokens, *last));
  }
  if (!problems.empty()) throw SceneError(std::move(problems));
}

[[noreturn]] void fail(const std::string& field, const std::string& message) {
  throw SceneError(field, message);
}

std::string field_names(const pb::Descriptor& type) {
  std::string names;
  for (int i = 0; i < type.field_count(); ++i) names += (i ? ", " : "") + type.field(i)->name();
  return names;
}

// Doubles in protobuf's own text, %.15g or else %.17g where that does not read back the same, but by
// std::to_chars and std::from_chars: through glibc's printf and strtod, storing a state of 2,300 bodies
// took longer than reading it.
class DoublePrinter : public pb::TextFormat::FastFieldValuePrinter {
 public:
  void PrintDouble(double value, pb::TextFormat::BaseTextGenerator* generator) const override {
    if (!std::isfinite(value)) return FastFieldValuePrinter::PrintDouble(value, generator);
    char text[32];
    const auto written = [&](int precision) {
      return std::to_chars(text, text + sizeof text, value, std::chars_format::general, precision).ptr;
    };
    const char* end = written(15);
    double read = 0;
    std::from_chars(text, end, read);
    if (read != value) end = written(17);
    generator->Print(text, end - text);
  }
};

// Scene text's printer: one that prints each body on one line (a state holds thousands) is the inner.
pb::TextFormat::Printer scene_printer(bool single_line) {
  pb::TextFormat::Printer printer;
  printer.SetSingleLineMode(single_line);
  printer.SetDefaultFieldValuePrinter(new DoublePrinter);  // the printer owns it
  return printer;
}

class SingleLinePrinter : public pb::TextFormat::MessagePrinter {
 public:
  void Print(const pb::Message& message, bool, pb::TextFormat::BaseTextGenerator* generator) const override {
    std::string line;
    printer_.PrintToString(message, &line);
    generator->PrintString(line);
  }

 private:
  const pb::TextFormat::Printer printer_ = scene_printer(true);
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
    if (status.ok()) return;
    const std::string error(status.message());
    const std::string what = origin + ": not a valid JSON " + std::string(kind) + ": ";
    // A bad value's message starts with its field's path: "(particles.count): invalid value 1.5 ...".
    if (const auto close = error.find("): "); error.starts_with('(') && close != std::string::npos)
      fail(error.substr(1, close - 1), what + error.substr(close + 3));
    fail(origin, what + error);
  }
  parse_text_listing_every_error(content, origin, message);
}

bool looks_like_json(std::string_view content) {
  for (char c : content)
    if (!std::isspace(static_cast<unsigned char>(c))) return c == '{';
  return false;
}

void read_message_file(const std::filesystem::path& path, std::string_view kind, pb::Message& message) {
  const std::string file = std::string(kind) + " file";
  std::optional<std::string> content;
  try {
    content = read_file(path);
  } catch (const UnfitFileError& e) {
    fail(path.string(), e.reason() + " (a " + file + " is read whole)");
  }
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
  pb::TextFormat::Printer printer = scene_printer(false);
  printer.RegisterMessagePrinter(v1::Body::descriptor(), new SingleLinePrinter);  // the printer owns it
  std::string text;
  printer.PrintToString(scene, &text);
  return text;
}

std::string print_scene_json(const v1::Scene& scene) {
  pb::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.preserve_proto_field_names = true;
  std::string json;
  if (const auto status = pb::util::MessageToJsonString(scene, &json, options); !status.ok())
    throw std::runtime_error("cannot print the scene as JSON: " + status.ToString());
  return json;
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

namespace {
// Whether an override of `path` sets `field` (itself or a message holding it: "run.startup" sets
// "run.startup.duration").
bool overrides_field(std::string_view assignment, std::string_view field) {
  const std::string_view path = trim(assignment.substr(0, assignment.find('=')));
  return field == path || (field.starts_with(path) && field[path.size()] == '.');
}
}  // namespace

std::vector<std::string> apply_overrides(v1::Scene& scene, const std::vector<std::string>& assignments) {
  const double duration_before = scene.run().has_duration() ? scene.run().duration() : 0;  // 0: not given
  for (const std::string& assignment : assignments) apply_override(scene, assignment);
  const auto overridden = [&](std::string_view field) {
    return std::any_of(assignments.begin(), assignments.end(),
                       [&](const std::string& assignment) { return overrides_field(assignment, field); });
  };
  const double duration = scene.run().duration();
  if (!(duration_before > 0) || !overridden("run.duration") || !(duration > 0) || !(duration < duration_before))
    return {};
  // Each phase that no longer fits keeps its share of the run, rounded as a person would write it.
  const double share = duration / duration_before;
  std::vector<std::string> notes;
  const auto shorten = [&](const char* field, double value, auto&& set) {
    const double scaled = std::stod(six_digits(value * share));
    set(scaled);
    notes.push_back(std::string(field) + " = " + six_digits(value) + " s does not fit in run.duration = " +
                    six_digits(duration) + " s: scaled with it to " + six_digits(scaled) + " s (--set " + field +
                    "=... to choose)");
  };
  v1::Run& run = *scene.mutable_run();
  if (run.has_startup() && run.startup().has_duration() && run.startup().duration() >= duration &&
      !overridden("run.startup.duration"))
    shorten("run.startup.duration", run.startup().duration(),
            [&](double value) { run.mutable_startup()->set_duration(value); });
  v1::Measure& measure = *scene.mutable_measure();
  if (measure.has_settle_time() && measure.settle_time() >= duration && !overridden("measure.settle_time"))
    shorten("measure.settle_time", measure.settle_time(), [&](double value) { measure.set_settle_time(value); });
  if (measure.ByteSizeLong() == 0) scene.clear_measure();  // left as it was: absent
  return notes;
}

}  // namespace pipeflow::scene
