#include "output.h"

#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "cli_choice.h"

namespace pipeflow::client {

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

enum class Notation { csv, json };

// Columns are aligned by code points, so that "±" and "σ" count once.
std::size_t display_width(std::string_view text) {
  return static_cast<std::size_t>(std::count_if(
      text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

std::string table_text(const Cell& cell) {
  return std::visit(Overloaded{
                        [](std::monostate) { return std::string(); },
                        [](const std::string& text) { return text; },
                        [](double x) { return formatted("%.4g", x); },
                        [](std::uint64_t n) { return std::to_string(n); },
                        [](bool yes) { return std::string(yes ? "yes" : "no"); },
                        [](Percent p) { return formatted("%.0f%%", p.value); },
                        [](MeanWithError e) { return formatted("%.4g ± %.2g", e.mean, e.standard_error); },
                    },
                    cell);
}

// The shortest text that reads back as the same double; JSON has no NaN or Inf, so null there.
std::string number_text(double x, Notation notation) {
  if (notation == Notation::json && !std::isfinite(x)) return "null";
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

std::vector<std::string> machine_keys(const Column& column) {
  if (column.with_error) return {column.key + "_mean", column.key + "_se"};
  return {column.key};
}

// The cell as CSV fields or JSON values: two for a column with errors, one otherwise.
std::vector<std::string> machine_values(const Column& column, const Cell& cell, Notation notation) {
  using Values = std::vector<std::string>;
  const std::string empty = notation == Notation::json ? "null" : "";
  return std::visit(
      Overloaded{
          [&](std::monostate) { return Values(column.with_error ? 2 : 1, empty); },
          [&](const std::string& text) {
            return Values{notation == Notation::json ? json_quoted(text) : csv_field(text)};
          },
          [&](double x) {  // in a column with errors: a value that has none
            return column.with_error ? Values{number_text(x, notation), empty} : Values{number_text(x, notation)};
          },
          [](std::uint64_t n) { return Values{std::to_string(n)}; },
          [](bool yes) { return Values{yes ? "true" : "false"}; },
          [&](Percent p) { return Values{number_text(p.value, notation)}; },
          [&](MeanWithError e) {
            return Values{number_text(e.mean, notation), number_text(e.standard_error, notation)};
          },
      },
      cell);
}

std::string csv_line(const std::vector<std::string>& fields) {
  std::string line;
  for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
  return line + '\n';
}

std::string csv_header(const std::vector<Column>& columns) {
  std::vector<std::string> fields;
  for (const Column& column : columns)
    for (const std::string& key : machine_keys(column)) fields.push_back(csv_field(key));
  return csv_line(fields);
}

std::string csv_row(const std::vector<Column>& columns, const std::vector<Cell>& cells) {
  std::vector<std::string> fields;
  for (std::size_t i = 0; i < columns.size(); ++i)
    for (std::string& value : machine_values(columns[i], cells.at(i), Notation::csv))
      fields.push_back(std::move(value));
  return csv_line(fields);
}

std::string json_object(const std::vector<Column>& columns, const std::vector<Cell>& cells) {
  std::string object;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    const std::vector<std::string> keys = machine_keys(columns[i]);
    const std::vector<std::string> values = machine_values(columns[i], cells.at(i), Notation::json);
    for (std::size_t k = 0; k < keys.size(); ++k)
      object += (object.empty() ? "{" : ", ") + json_quoted(keys[k]) + ": " + values.at(k);
  }
  return (object.empty() ? "{" : object) + "}";
}

const std::string& title_of(const Column& column) { return column.title.empty() ? column.key : column.title; }

void print_aligned(std::ostream& out, const Table& table) {
  std::vector<std::vector<std::string>> lines{{}};
  for (const Column& column : table.columns) lines.front().push_back(title_of(column));
  for (const auto& row : table.rows) {
    lines.emplace_back();
    for (std::size_t i = 0; i < table.columns.size(); ++i) lines.back().push_back(table_text(row.at(i)));
  }
  std::vector<std::size_t> widths(table.columns.size(), 0);
  for (const auto& line : lines)
    for (std::size_t i = 0; i < line.size(); ++i) widths[i] = std::max(widths[i], display_width(line[i]));
  for (const auto& line : lines) {
    std::string text;
    for (std::size_t i = 0; i < line.size(); ++i) {
      text += line[i];
      if (i + 1 < line.size()) text += std::string(widths[i] - display_width(line[i]) + 2, ' ');
    }
    text.erase(text.find_last_not_of(' ') + 1);
    out << text << '\n';
  }
}
}  // namespace

void add_output_option(CLI::App& command, OutputFormat& format) {
  add_choice_option(
      command, "-o,--output",
      {{"table", OutputFormat::table}, {"json", OutputFormat::json}, {"csv", OutputFormat::csv}}, format,
      "Output format (default table)");
}

void print_table(std::ostream& out, const Table& table, OutputFormat format) {
  switch (format) {
    case OutputFormat::table:
      print_aligned(out, table);
      break;
    case OutputFormat::csv:
      out << csv_header(table.columns);
      for (const auto& row : table.rows) out << csv_row(table.columns, row);
      break;
    case OutputFormat::json: {
      std::vector<std::string> objects;
      for (const auto& row : table.rows) objects.push_back(json_object(table.columns, row));
      print_json_array(out, objects);
      break;
    }
  }
}

void print_record(std::ostream& out, const std::vector<Column>& columns, const std::vector<Cell>& values,
                  OutputFormat format) {
  switch (format) {
    case OutputFormat::table:
      for (std::size_t i = 0; i < columns.size(); ++i)
        out << title_of(columns[i]) << ": " << table_text(values.at(i)) << '\n';
      break;
    case OutputFormat::csv:
      out << csv_header(columns) << csv_row(columns, values);
      break;
    case OutputFormat::json:
      out << json_object(columns, values) << '\n';
      break;
  }
}

void print_json_array(std::ostream& out, const std::vector<std::string>& values) {
  if (values.empty()) {
    out << "[]\n";
    return;
  }
  for (std::size_t i = 0; i < values.size(); ++i) out << (i == 0 ? "[\n  " : ",\n  ") << values[i];
  out << "\n]\n";
}

std::string json_quoted(std::string_view text) {
  std::string quoted = "\"";
  for (char c : text) {
    switch (c) {
      case '"':
        quoted += "\\\"";
        break;
      case '\\':
        quoted += "\\\\";
        break;
      case '\n':
        quoted += "\\n";
        break;
      case '\r':
        quoted += "\\r";
        break;
      case '\t':
        quoted += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
          quoted += formatted("\\u%04x", static_cast<unsigned>(c));
        else
          quoted += c;
    }
  }
  return quoted + '"';
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

std::string message_to_json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  options.always_print_primitive_fields = true;  // every key present, so that scripts need no defaults
  std::string json;
  if (const auto status = google::protobuf::util::MessageToJsonString(message, &json, options); !status.ok())
    throw std::runtime_error("cannot print a " + message.GetTypeName() +
                             " as JSON: " + std::string(status.message()));
  return json;
}

}  // namespace pipeflow::client
