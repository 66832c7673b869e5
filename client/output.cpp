#include "output.h"

#include <algorithm>
#include <charconv>
#include <stdexcept>
#include <utility>

#include "cli_choice.h"

namespace pipeflow::client {

namespace {
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};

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

std::vector<std::string> csv_keys(const Column& column) {
  if (column.with_error) return {column.key + "_mean", column.key + "_se"};
  return {column.key};
}

// The cell as CSV fields: two for a column with errors, one otherwise.
std::vector<std::string> csv_fields(const Column& column, const Cell& cell) {
  using Fields = std::vector<std::string>;
  return std::visit(
      Overloaded{
          [&](std::monostate) { return Fields(column.with_error ? 2 : 1, ""); },
          [](const std::string& text) { return Fields{csv_field(text)}; },
          [&](double x) {  // in a column with errors: a value that has none
            return column.with_error ? Fields{number_text(x), ""} : Fields{number_text(x)};
          },
          [](std::uint64_t n) { return Fields{std::to_string(n)}; },
          [](bool yes) { return Fields{yes ? "true" : "false"}; },
          [](Percent p) { return Fields{number_text(p.value)}; },
          [](MeanWithError e) { return Fields{number_text(e.mean), number_text(e.standard_error)}; },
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
    for (const std::string& key : csv_keys(column)) fields.push_back(csv_field(key));
  return csv_line(fields);
}

std::string csv_row(const std::vector<Column>& columns, const std::vector<Cell>& cells) {
  std::vector<std::string> fields;
  for (std::size_t i = 0; i < columns.size(); ++i)
    for (std::string& field : csv_fields(columns[i], cells.at(i))) fields.push_back(std::move(field));
  return csv_line(fields);
}

// The first code points of `text` that fill `width` columns (all of it when it is narrower).
std::string_view first_columns(std::string_view text, std::size_t width) {
  std::size_t end = 0;
  for (std::size_t points = 0; end < text.size(); ++end)
    if ((static_cast<unsigned char>(text[end]) & 0xC0) != 0x80 && points++ == width) break;
  return text.substr(0, end);
}

const std::string& title_of(const Column& column) { return column.title.empty() ? column.key : column.title; }

// Narrows the widest columns that are wider than their floor one code point at a time, so that they end
// up alike, until the line fits in kTableWidth; not at all when even the floors do not fit.
void fit_widths(std::vector<std::size_t>& widths, const std::vector<std::size_t>& floors) {
  std::size_t line_width = 2 * (widths.size() - 1), narrowest_line = line_width;
  for (std::size_t i = 0; i < widths.size(); ++i) {
    line_width += widths[i];
    narrowest_line += floors[i];
  }
  if (narrowest_line > kTableWidth) return;  // wrapping would make it longer, not narrow enough
  for (; line_width > kTableWidth; --line_width) {
    std::size_t widest = widths.size();
    for (std::size_t i = 0; i < widths.size(); ++i)
      if (widths[i] > floors[i] && (widest == widths.size() || widths[i] > widths[widest])) widest = i;
    if (widest == widths.size()) return;
    --widths[widest];
  }
}

// Its longest run of characters without a space, in code points.
std::size_t longest_word(std::string_view text) {
  std::size_t longest = 0;
  for (std::size_t start = 0; start <= text.size();) {
    const std::size_t space = std::min(text.find(' ', start), text.size());
    longest = std::max(longest, display_width(text.substr(start, space - start)));
    start = space + 1;
  }
  return longest;
}

void print_aligned(std::ostream& out, const Table& table) {
  std::vector<std::vector<std::string>> rows{{}};
  for (const Column& column : table.columns) rows.front().push_back(title_of(column));
  for (const auto& row : table.rows) {
    rows.emplace_back();
    for (std::size_t i = 0; i < table.columns.size(); ++i) rows.back().push_back(table_text(row.at(i)));
  }
  std::vector<std::size_t> widths(table.columns.size(), 0);
  for (const auto& row : rows)
    for (std::size_t i = 0; i < row.size(); ++i) widths[i] = std::max(widths[i], display_width(row[i]));
  // Texts wrap, and headers at their spaces; numbers are never cut, so a table whose numbers alone are
  // wider than kTableWidth stays as it is.
  std::vector<std::size_t> floors(table.columns.size());
  for (std::size_t i = 0; i < table.columns.size(); ++i) floors[i] = longest_word(title_of(table.columns[i]));
  for (std::size_t r = 0; r < table.rows.size(); ++r)
    for (std::size_t i = 0; i < table.columns.size(); ++i)
      if (!std::holds_alternative<std::string>(table.rows[r].at(i)))
        floors[i] = std::max(floors[i], display_width(rows[r + 1][i]));
  fit_widths(widths, floors);
  for (const auto& row : rows) {
    // A cell wider than its column goes on over the row's next lines.
    std::vector<std::vector<std::string>> cells;
    std::size_t height = 1;
    for (std::size_t i = 0; i < row.size(); ++i) {
      cells.push_back(wrapped(row[i], widths[i]));
      height = std::max(height, cells.back().size());
    }
    for (std::size_t l = 0; l < height; ++l) {
      std::string text;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const std::string cell = l < cells[i].size() ? cells[i][l] : "";
        text += cell;
        if (i + 1 < cells.size()) text += std::string(widths[i] - display_width(cell) + 2, ' ');
      }
      text.erase(text.find_last_not_of(' ') + 1);
      out << text << '\n';
    }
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
    case OutputFormat::json:
      throw std::logic_error("a table has no JSON: print the message it shows");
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
      throw std::logic_error("a record has no JSON: print the message it shows");
  }
}

void print_response(std::ostream& out, const google::protobuf::Message& response, const std::vector<Column>& columns,
                    const std::vector<Cell>& values, OutputFormat format) {
  if (format == OutputFormat::json)
    print_json(out, response);
  else
    print_record(out, columns, values, format);
}

std::vector<std::string> wrapped(std::string_view text, std::size_t width) {
  width = std::max<std::size_t>(width, 1);  // so that a cut always takes something
  std::vector<std::string> lines{""};
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t space = std::min(text.find(' ', start), text.size());
    std::string_view word = text.substr(start, space - start);
    start = space + 1;
    if (!lines.back().empty() && display_width(lines.back()) + 1 + display_width(word) > width) lines.emplace_back();
    while (display_width(word) > width) {  // a word wider than a line is cut
      if (!lines.back().empty()) lines.emplace_back();
      const std::string_view piece = first_columns(word, width);
      lines.back() = piece;
      lines.emplace_back();
      word.remove_prefix(piece.size());
    }
    if (!lines.back().empty()) lines.back() += ' ';
    lines.back() += word;
  }
  if (lines.size() > 1 && lines.back().empty()) lines.pop_back();
  return lines;
}

void print_json(std::ostream& out, const google::protobuf::Message& message) { out << to_json(message) << '\n'; }

std::string number_text(double x) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + '"';
}

}  // namespace pipeflow::client
