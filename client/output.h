#pragma once
// What commands print on stdout, in the three formats of -o: aligned columns for people, CSV (RFC 4180)
// and JSON.
#include <google/protobuf/message.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace pipeflow::client {

enum class OutputFormat { table, json, csv };

// Adds -o/--output table|json|csv to a command.
void add_output_option(CLI::App& command, OutputFormat& format);

// A fraction in percent: "42%" in a table, the number elsewhere.
struct Percent {
  double value;
};

// A mean with its standard error: one "mean ± se" cell in a table, two columns in CSV and two keys in
// JSON, named KEY_mean and KEY_se.
struct MeanWithError {
  double mean;
  double standard_error;
};

// std::monostate is an empty cell: blank in a table and CSV, null in JSON.
using Cell = std::variant<std::monostate, std::string, double, std::uint64_t, bool, Percent, MeanWithError>;

struct Column {
  std::string key;          // the CSV header and the JSON key
  std::string title = {};   // the table header; the key when empty
  bool with_error = false;  // its cells are MeanWithError (or empty): two CSV columns and JSON keys
};

struct Table {
  std::vector<Column> columns;
  std::vector<std::vector<Cell>> rows;  // each with one cell per column
};

// Table: a header and aligned columns. CSV: a header line and one line per row. JSON: an array with one
// object per row, one row per line.
void print_table(std::ostream& out, const Table& table, OutputFormat format);

// One record: "key: value" lines in a table, a header and one line in CSV, one object in JSON.
void print_record(std::ostream& out, const std::vector<Column>& columns, const std::vector<Cell>& values,
                  OutputFormat format);

// An array of JSON values, one a line.
void print_json_array(std::ostream& out, const std::vector<std::string>& values);

// A JSON string literal.
std::string json_quoted(std::string_view text);
// A CSV field, quoted when it holds a comma, a quote or a line break.
std::string csv_field(std::string_view text);
// The message as one line of JSON: proto field names, fields at their default values included.
std::string message_to_json(const google::protobuf::Message& message);

// printf into a std::string (libstdc++ 12 has no std::format).
template <class... Args>
std::string formatted(const char* format, Args... args) {
  const int size = std::snprintf(nullptr, 0, format, args...);
  std::string text(static_cast<std::size_t>(size) + 1, '\0');
  std::snprintf(text.data(), text.size(), format, args...);
  text.pop_back();
  return text;
}

}  // namespace pipeflow::client
