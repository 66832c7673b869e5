#pragma once
// What commands print on stdout, in the three formats of -o: aligned columns for people, CSV (RFC 4180)
// and JSON. JSON is always a message of the contract (or an array of them) in protobuf's JSON mapping
// (pipeflow::to_json), never a table: one shape for a job, a summary or a study, whichever command prints
// it, and a new field of the proto reaches scripts without a change here.
#include <google/protobuf/message.h>

#include <CLI/CLI.hpp>
#include <cstdint>
#include <cstdio>
#include <ostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "pipeflow/v1/json_mapping.h"

namespace pipeflow::client {

enum class OutputFormat { table, json, csv };

// Adds -o/--output table|json|csv to a command.
void add_output_option(CLI::App& command, OutputFormat& format);

// A fraction in percent: "42%" in a table, the number elsewhere.
struct Percent {
  double value;
};

// A mean with its standard error: one "mean ± se" cell in a table, two columns in CSV, named KEY_mean
// and KEY_se.
struct MeanWithError {
  double mean;
  double standard_error;
};

// std::monostate is an empty cell, blank.
using Cell = std::variant<std::monostate, std::string, double, std::uint64_t, bool, Percent, MeanWithError>;

struct Column {
  std::string key;          // the CSV header
  std::string title = {};   // the table header; the key when empty
  bool with_error = false;  // its cells are MeanWithError (or empty): two CSV columns
};

struct Table {
  std::vector<Column> columns;
  std::vector<std::vector<Cell>> rows;  // each with one cell per column
};

// Aligned tables are at most this wide, in code points.
inline constexpr std::size_t kTableWidth = 100;

// Table: a header and aligned columns. Where a line would be wider than kTableWidth, the widest columns
// are narrowed and their cells go on over the next lines: texts anywhere, headers at their spaces,
// numbers not at all (a table whose numbers alone are wider keeps its widths). CSV: a header line and
// one line per row. The format is table or csv: JSON is a message's (print_json), and asking for it here
// is a logic_error.
void print_table(std::ostream& out, const Table& table, OutputFormat format);

// One record: "key: value" lines in a table, a header and one line in CSV (table or csv, as above).
void print_record(std::ostream& out, const std::vector<Column>& columns, const std::vector<Cell>& values,
                  OutputFormat format);

// The message on one line, in protobuf's JSON mapping (pipeflow::to_json).
void print_json(std::ostream& out, const google::protobuf::Message& message);
// A command's answer: the response message in JSON, otherwise the record of `columns` and `values`.
void print_response(std::ostream& out, const google::protobuf::Message& response, const std::vector<Column>& columns,
                    const std::vector<Cell>& values, OutputFormat format);
// The messages as a JSON array, one a line ("[]" when there are none).
template <class Message>
void print_json_array(std::ostream& out, const std::vector<Message>& messages) {
  if (messages.empty()) {
    out << "[]\n";
    return;
  }
  for (std::size_t i = 0; i < messages.size(); ++i) out << (i == 0 ? "[\n  " : ",\n  ") << to_json(messages[i]);
  out << "\n]\n";
}

// The text in lines of at most `width` code points, broken at spaces (a longer word is cut).
std::vector<std::string> wrapped(std::string_view text, std::size_t width);

// The shortest text that reads back as the same double (CSV numbers, tables' plain numbers).
std::string number_text(double x);

// A CSV field, quoted when it holds a comma, a quote or a line break.
std::string csv_field(std::string_view text);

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
