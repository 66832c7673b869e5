#include "figures.h"

#include <plplot/plplot.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "errors.h"
#include "output.h"

namespace pipeflow::client {
namespace {

constexpr int kWidth = 1000, kHeight = 600;

constexpr int kFirstSeriesColour = 2;  // cmap0: 0 is the background, 1 black, then kSeriesColours
constexpr int kSeriesColourCount = std::size(kSeriesColours);
constexpr int kNameColour = kFirstSeriesColour + kSeriesColourCount;

// Black on white and the series' colours; the fields set their colour map themselves.
void set_colours() {
  plscolbg(255, 255, 255);
  plscol0(1, 0, 0, 0);
  for (int i = 0; i < kSeriesColourCount; ++i)
    plscol0(kFirstSeriesColour + i, kSeriesColours[i][0], kSeriesColours[i][1], kSeriesColours[i][2]);
  plscol0(kNameColour, kNameGrey[0], kNameGrey[1], kNameGrey[2]);
}

// cmap1 from RGB control points evenly spaced over [0, 1].
void set_colour_map(const std::vector<std::array<unsigned char, 3>>& points) {
  std::vector<PLFLT> position, red, green, blue;
  for (std::size_t i = 0; i < points.size(); ++i) {
    position.push_back(static_cast<double>(i) / static_cast<double>(points.size() - 1));
    red.push_back(points[i][0] / 255.0);
    green.push_back(points[i][1] / 255.0);
    blue.push_back(points[i][2] / 255.0);
  }
  plscmap1n(256);
  plscmap1l(1, static_cast<PLINT>(points.size()), position.data(), red.data(), green.data(), blue.data(), nullptr);
}

// Viridis, dark to light and perceptually even, for values of one sign; for a range of both signs blue,
// white at 0, red.
void set_colour_map(bool diverging) {
  if (diverging)
    set_colour_map({{kDivergingLow[0], kDivergingLow[1], kDivergingLow[2]},
                    {103, 169, 207},
                    {247, 247, 247},
                    {239, 138, 98},
                    {kDivergingHigh[0], kDivergingHigh[1], kDivergingHigh[2]}});
  else
    set_colour_map({{kSequentialLow[0], kSequentialLow[1], kSequentialLow[2]},
                    {72, 40, 120},
                    {62, 74, 137},
                    {49, 104, 142},
                    {38, 130, 142},
                    {31, 158, 137},
                    {53, 183, 121},
                    {109, 205, 89},
                    {kSequentialHigh[0], kSequentialHigh[1], kSequentialHigh[2]}});
}

// Starts the stream whose device and page the caller has set, runs draw, and closes it.
void draw_stream(const std::function<void()>& draw) {
  set_colours();
  plinit();
  plcol0(1);
  draw();
  plend();
}

// Opens a PLplot stream on `device` (pngcairo, svgcairo, pdfcairo), runs draw, and closes it.
void with_page(const char* device, const std::string& file, const std::function<void()>& draw) {
  plsdev(device);
  plsfnam(file.c_str());
  plspage(0, 0, kWidth, kHeight, 0, 0);
  draw_stream(draw);
}

std::filesystem::path with_extension(const std::filesystem::path& stem, const char* extension) {
  std::filesystem::path file = stem;
  file += extension;
  return file;
}

// STEM.png, .svg and .pdf drawn by `draw`, and STEM.csv written by `write_csv`.
std::vector<std::filesystem::path> every_format(const std::filesystem::path& stem, const std::function<void()>& draw,
                                                const std::function<void(std::ostream&)>& write_csv) {
  check_writable_directory(stem);
  std::vector<std::filesystem::path> written;
  for (const auto& [device, extension] :
       {std::pair{"pngcairo", ".png"}, std::pair{"svgcairo", ".svg"}, std::pair{"pdfcairo", ".pdf"}}) {
    written.push_back(with_extension(stem, extension));
    with_page(device, written.back().string(), draw);
  }
  written.push_back(with_extension(stem, ".csv"));
  std::ofstream csv(written.back());
  write_csv(csv);
  if (!csv.flush()) throw ClientError(ExitCode::other, "cannot write " + written.back().string());
  return written;
}

// `value` to `digits` significant digits, as %g writes them.
std::string significant_digits(double value, int digits) {
  char text[32];
  return {text, std::to_chars(text, text + sizeof text, value, std::chars_format::general, digits).ptr};
}
// For titles: 1.2, 0.0126.
std::string three_digits(double value) { return significant_digits(value, 3); }
// For the slabs' heights in a CSV's header, apart for up to 10^5 slabs: 0.000602410.
std::string six_digits(double value) { return significant_digits(value, 6); }

// "phi", "mdot [kg/s]": a CSV column of a quantity.
std::string column(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

// The axis or colour bar title of a quantity shown in units of 10^exponent: "E#dkin#u [10#u-6#d J]".
std::string axis_title(const std::string& symbol, const std::string& unit, int exponent) {
  if (exponent == 0) return unit.empty() ? symbol : symbol + " [" + unit + "]";
  return symbol + " [10#u" + std::to_string(exponent) + "#d" + (unit.empty() ? "" : " " + unit) + "]";
}

void check(const Field& field) {
  if (field.times.empty() || field.slabs == 0 || field.values.size() != field.times.size() * field.slabs ||
      !(field.length > 0))
    throw std::invalid_argument("the field '" + field.title + "' is empty or not times x slabs");
}

// Tick labels of up to 5 characters (0.015) rather than a separate "(x10^-2)" beside the axis, which
// falls off the page.
void short_tick_labels() {
  plsxax(5, 0);
  plsyax(5, 0);
}

// A dashed vertical line at t across the plot, where the statistics start.
void mark_steady_from(double t, double y_low, double y_high) {
  const PLFLT x[] = {t, t}, y[] = {y_low, y_high};
  pllsty(2);
  plwidth(2);
  plline(2, x, y);
  pllsty(1);
  plwidth(1);
}

void draw_field(const Field& field) {
  const std::size_t samples = field.times.size();
  const ColourRange range = colour_range(field);
  const int exponent = display_exponent(std::max(std::abs(range.low), std::abs(range.high)));
  const double scale = std::pow(10.0, -exponent);
  const double low = range.low * scale, high = range.high * scale;
  const auto [least, most] = std::minmax_element(field.values.begin(), field.values.end());
  // Values beyond the range take the colour of its end (plimagefr would leave them out).
  std::vector<double> values = field.values;
  for (double& value : values) value = std::clamp(value * scale, low, high);
  std::vector<PLFLT*> columns(samples);  // plimage takes [x][y]: time first, as the file
  for (std::size_t i = 0; i < samples; ++i) columns[i] = &values[i * field.slabs];
  const double t0 = field.times.front(), t1 = samples > 1 ? field.times.back() : t0 + 1e-9;

  set_colour_map(range.diverging);
  short_tick_labels();
  pladv(0);
  plvpor(kPlotArea.left, kPlotArea.right, kPlotArea.bottom, kPlotArea.top);
  plwind(t0, t1, 0, field.length);
  // plimagefr rather than plimage, whose colours span the data's own minimum and maximum.
  plimagefr(columns.data(), static_cast<PLINT>(samples), static_cast<PLINT>(field.slabs), t0, t1, 0, field.length,
            low, high, low, high, nullptr, nullptr);
  // White stands out on every colour of the sequential map, black on the diverging one's.
  plcol0(range.diverging ? 1 : 0);
  if (field.steady_from > t0 && field.steady_from < t1) mark_steady_from(field.steady_from, 0, field.length);
  plcol0(1);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab("t [s]", "z [m]", field.title.c_str());

  // The colour bar right of the plot, with a triangle at each end beyond which values were cut off.
  PLFLT bar_width = 0, bar_height = 0;
  const std::string label = axis_title(field.symbol, field.unit, exponent) + ", colours: " + range.basis;
  const char* labels[] = {label.c_str()};
  PLINT label_opts[] = {PL_COLORBAR_LABEL_RIGHT};
  const char* axis_opts[] = {"bcvtm"};
  PLINT sub_ticks[] = {0};
  PLFLT ticks[] = {0.0};
  PLINT n_values[] = {2};
  PLFLT limits[] = {low, high};
  PLFLT* range_values[] = {limits};
  const PLINT caps =
      (*least < range.low ? PL_COLORBAR_CAP_LOW : 0) | (*most > range.high ? PL_COLORBAR_CAP_HIGH : 0);
  plcolorbar(&bar_width, &bar_height, PL_COLORBAR_IMAGE | PL_COLORBAR_SHADE_LABEL | caps, PL_POSITION_RIGHT, 0.03, 0,
             0.04, kPlotArea.top - kPlotArea.bottom - 0.1, 0, 1, 1, 0, 1, 0, 0, 1, label_opts, labels, 1, axis_opts,
             ticks, sub_ticks, n_values, range_values);
}

void write_field_csv(const Field& field, std::ostream& out) {
  out << "t [s]";
  const double slab_height = field.length / static_cast<double>(field.slabs);
  for (std::size_t k = 0; k < field.slabs; ++k)
    out << ',' << csv_field(column(field.name, field.unit) + " at z = " +
                            six_digits((static_cast<double>(k) + 0.5) * slab_height) + " m");
  out << '\n';
  for (std::size_t i = 0; i < field.times.size(); ++i) {
    out << number_text(field.times[i]);
    for (std::size_t k = 0; k < field.slabs; ++k) out << ',' << number_text(field.values[i * field.slabs + k]);
    out << '\n';
  }
}

void check(const Series& series) {
  if (series.times.empty() || series.times.size() != series.values.size())
    throw std::invalid_argument("the series '" + series.title + "' is empty or ragged");
}

void draw_series(const Series& series) {
  const auto [low, high] = std::minmax_element(series.values.begin(), series.values.end());
  const int exponent = display_exponent(std::max(std::abs(*low), std::abs(*high)));
  const double scale = std::pow(10.0, -exponent);
  std::vector<double> values = series.values;
  for (double& value : values) value *= scale;
  const double y_low = *low * scale, y_high = *high * scale;
  const double margin = y_high > y_low ? 0.05 * (y_high - y_low) : 1;
  const double t0 = series.times.front(), t1 = series.times.back() > t0 ? series.times.back() : t0 + 1;
  short_tick_labels();
  pladv(0);
  plvpor(kPlotArea.left, kPlotArea.right + 0.1, kPlotArea.bottom, kPlotArea.top);
  plwind(t0, t1, y_low - margin, y_high + margin);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab("t [s]", axis_title(series.symbol, series.unit, exponent).c_str(), series.title.c_str());
  if (series.steady_from > t0 && series.steady_from < t1) {
    mark_steady_from(series.steady_from, y_low - margin, y_high + margin);
    plptex(series.steady_from, y_high + 0.5 * margin, 1, 0, -0.02, "statistics from here →");
  }
  plcol0(kFirstSeriesColour);
  plwidth(2);
  plline(static_cast<PLINT>(series.times.size()), series.times.data(), values.data());
  plwidth(1);
}

void write_series_csv(const Series& series, std::ostream& out) {
  out << "t [s]," << csv_field(column(series.name, series.unit)) << '\n';
  for (std::size_t i = 0; i < series.times.size(); ++i)
    out << number_text(series.times[i]) << ',' << number_text(series.values[i]) << '\n';
}

// A figure's series in the coordinates of its axes (log10 of the values on a log axis), without the
// points a log axis cannot show, and the window around them.
struct FigureLayout {
  struct Series {
    std::vector<double> x, y, low, high;  // low, high: the error bar's ends; empty without errors
    std::vector<std::string> names;       // of each point; empty without names
  };
  std::vector<Series> series;
  double x_min, x_max, y_min, y_max;
};

// Throws std::invalid_argument for a ragged series or nothing to draw: before any page is opened.
FigureLayout lay_out(const v1::Figure& figure) {
  FigureLayout layout;
  const double inf = std::numeric_limits<double>::infinity();
  double x_low = inf, x_high = -inf, y_low = inf, y_high = -inf;
  const auto on_axis = [](double v, bool log) { return log ? (v > 0 ? std::log10(v) : NAN) : v; };
  for (const v1::FigureSeries& given : figure.series()) {
    if (given.x_size() != given.y_size() || (given.y_error_size() != 0 && given.y_error_size() != given.y_size()) ||
        (given.point_labels_size() != 0 && given.point_labels_size() != given.y_size()))
      throw std::invalid_argument("the series '" + given.label() + "' of '" + figure.title() +
                                  "' is ragged: x, y, y_error and point_labels differ in length");
    FigureLayout::Series& drawn = layout.series.emplace_back();
    for (int i = 0; i < given.x_size(); ++i) {
      const double x = on_axis(given.x(i), figure.log_x()), y = on_axis(given.y(i), figure.log_y());
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      drawn.x.push_back(x);
      drawn.y.push_back(y);
      x_low = std::min(x_low, x);
      x_high = std::max(x_high, x);
      y_low = std::min(y_low, y);
      y_high = std::max(y_high, y);
      if (given.point_labels_size() != 0) drawn.names.push_back(given.point_labels(i));
      if (given.y_error_size() == 0) continue;
      // An error bar reaching 0 or below on a log axis is drawn to the window's bottom.
      const double low = on_axis(given.y(i) - given.y_error(i), figure.log_y());
      const double high = on_axis(given.y(i) + given.y_error(i), figure.log_y());
      drawn.low.push_back(std::isfinite(low) ? low : -inf);
      drawn.high.push_back(high);
      if (std::isfinite(low)) y_low = std::min(y_low, low);
      y_high = std::max(y_high, high);
    }
  }
  if (!(x_low <= x_high)) throw std::invalid_argument("the figure '" + figure.title() + "' has no point to draw");
  const auto widen = [](double& low, double& high, bool log) {
    const double margin = high > low ? 0.05 * (high - low) : low != 0 ? 0.05 * std::abs(low) : 1;
    low -= margin;
    high += margin;
    if (log && std::floor(high) < low) {
      low = std::floor(low);
      high = std::ceil(high);
    }
  };
  widen(x_low, x_high, figure.log_x());
  widen(y_low, y_high, figure.log_y());
  layout.x_min = x_low;
  layout.x_max = x_high;
  layout.y_min = y_low;
  layout.y_max = y_high;
  for (FigureLayout::Series& drawn : layout.series)
    for (double& low : drawn.low) low = std::max(low, y_low);
  return layout;
}

// Code points of a UTF-8 text: about its width in characters.
std::size_t characters(const std::string& text) {
  return static_cast<std::size_t>(
      std::count_if(text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
}

// About how many characters the widest tick label of an axis over [low, high] takes: PLplot writes as
// many decimals as the spacing of its ticks (some 5 of them) needs, "0.014"; on a log axis "10^-3".
std::size_t widest_tick_label(double low, double high, bool log) {
  if (log) return 4;
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10((high - low) / 5))));
  const double largest = std::max(std::abs(low), std::abs(high));
  const int integer_digits = largest >= 1 ? static_cast<int>(std::floor(std::log10(largest))) + 1 : 1;
  return static_cast<std::size_t>(integer_digits + (decimals > 0 ? decimals + 1 : 0) + (low < 0 ? 1 : 0));
}

// Widths in PLplot's character heights, measured on the pages cairo draws: a digit of a tick label, an
// average character of a legend, and the gap between the axis and its tick labels.
constexpr double kDigitWidth = 0.9, kLetterWidth = 0.8, kTickLabelGap = 0.6;
// A character of a point's name, upright, generously: a name that runs past the window is cut off.
constexpr double kNameLetterWidth = 1.1;
// Where PLplot puts a log axis' labels, in character heights from the axis.
constexpr double kLogLabelGap = 1.6;

// The points' names, each once for all the points that share it and their x (the settings of a
// tradeoff, one x each, with a point per error): in grey, upright along that x, centred in the widest
// gap between the points there (or the window's edges), so that the points hide as little of it as they
// can, and inside the window.
void draw_point_names(const FigureLayout& layout) {
  std::map<double, std::vector<double>> heights;  // the points' y at each x
  std::map<std::pair<double, std::string>, bool> named;
  for (const FigureLayout::Series& drawn : layout.series)
    for (std::size_t i = 0; i < drawn.x.size(); ++i) {
      heights[drawn.x[i]].push_back(drawn.y[i]);
      if (i < drawn.names.size() && !drawn.names[i].empty()) named[{drawn.x[i], drawn.names[i]}] = true;
    }
  plcol0(kNameColour);
  plschr(0, 0.55);
  // A character's width along y in the window's units, to keep each name inside it.
  PLFLT default_height = 0, character_height = 0, page_left = 0, page_right = 0, page_bottom = 0, page_top = 0;
  PLFLT port_left = 0, port_right = 0, port_bottom = 0, port_top = 0;
  plgchr(&default_height, &character_height);
  plgspa(&page_left, &page_right, &page_bottom, &page_top);
  plgvpd(&port_left, &port_right, &port_bottom, &port_top);
  const double character = kNameLetterWidth * character_height /
                           ((port_top - port_bottom) * (page_top - page_bottom)) * (layout.y_max - layout.y_min);
  for (const auto& [at, unused] : named) {
    const auto& [x, name] = at;
    std::vector<double> edges = heights[x];
    edges.push_back(layout.y_min);
    edges.push_back(layout.y_max);
    std::sort(edges.begin(), edges.end());
    std::size_t widest = 0;
    for (std::size_t i = 1; i + 1 < edges.size(); ++i)
      if (edges[i + 1] - edges[i] > edges[widest + 1] - edges[widest]) widest = i;
    const double half_length = std::min(0.5 * character * static_cast<double>(characters(name)),
                                        0.5 * (layout.y_max - layout.y_min));
    const double middle = std::clamp(0.5 * (edges[widest] + edges[widest + 1]), layout.y_min + half_length,
                                     layout.y_max - half_length);
    plptex(x, middle, 0, 1, 0.5, name.c_str());
  }
  plschr(0, 1);
  plcol0(1);
}

// PLplot labels a log axis at its powers of ten alone: one that spans less than two decades gets 2 and
// 5 times them labelled too, "2", "50", "0.5", as PLplot writes its labels beside them.
void label_short_log_axis(double low, double high, bool x_axis) {
  if (high - low >= 2) return;
  for (int decade = static_cast<int>(std::floor(low)); decade <= static_cast<int>(std::ceil(high)); ++decade)
    for (const double multiple : {2.0, 5.0}) {
      const double at = decade + std::log10(multiple);
      if (at <= low || at >= high) continue;
      const std::string text = three_digits(multiple * std::pow(10.0, decade));
      if (x_axis)
        plmtex("b", kLogLabelGap, (at - low) / (high - low), 0.5, text.c_str());
      else
        plmtex("lv", kLogLabelGap, (at - low) / (high - low), 1.0, text.c_str());
    }
}


void draw_figure(const v1::Figure& figure, const FigureLayout& layout) {
  pladv(0);
  plvpor(kFigureArea.left, kFigureArea.right, kFigureArea.bottom, kFigureArea.top);
  plwind(layout.x_min, layout.x_max, layout.y_min, layout.y_max);
  plcol0(1);
  short_tick_labels();
  plbox(figure.log_x() ? "bcnstl" : "bcnst", 0, 0, figure.log_y() ? "bcnstvl" : "bcnstv", 0, 0);
  if (figure.log_x()) label_short_log_axis(layout.x_min, layout.x_max, true);
  if (figure.log_y()) label_short_log_axis(layout.y_min, layout.y_max, false);
  pllab(figure.x_axis().c_str(), "", figure.title().c_str());
  // The y title clear of the tick labels, however wide they are.
  const double tick_labels = kDigitWidth * static_cast<double>(widest_tick_label(layout.y_min, layout.y_max, figure.log_y()));
  plmtex("l", kTickLabelGap + tick_labels + 1.0, 0.5, 0.5, figure.y_axis().c_str());
  draw_point_names(layout);

  // Points as filled symbols, curves as lines of 2 px. Each group, and each series outside one, has the
  // next colour; each curve has the next line style of its group (or of the curves outside groups); the
  // legend shows the same.
  static const char* const kSymbols[] = {"●", "■", "▲", "◆", "▼"};
  const auto count = static_cast<std::size_t>(figure.series_size());
  std::vector<PLINT> options(count), colours(count), styles(count, 1);
  constexpr PLFLT kSymbolScale = 0.7;  // of the character height: dense histograms stay legible
  std::vector<PLFLT> widths(count, 2), scales(count, kSymbolScale);
  std::vector<PLINT> symbol_numbers(count, 1);
  std::vector<const char*> labels(count), symbols(count, "");
  std::map<std::string, PLINT> group_colours;
  std::map<std::string, int> group_curves;  // "" for the curves outside groups
  PLINT colours_used = 0;
  const auto colour_of = [&](const std::string& group) {
    if (const auto known = group_colours.find(group); !group.empty() && known != group_colours.end())
      return known->second;
    const PLINT colour = kFirstSeriesColour + colours_used++ % kSeriesColourCount;
    if (!group.empty()) group_colours[group] = colour;
    return colour;
  };
  int point_sets = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const v1::FigureSeries& given = figure.series(static_cast<int>(i));
    const FigureLayout::Series& drawn = layout.series[i];
    const auto n = static_cast<PLINT>(drawn.x.size());
    colours[i] = colour_of(given.group());
    labels[i] = given.label().c_str();
    plcol0(colours[i]);
    if (given.curve()) {
      options[i] = PL_LEGEND_LINE;
      styles[i] = 1 + group_curves[given.group()]++ % 8;  // PLplot's eight line styles: full, dashed, dotted, ...
      pllsty(styles[i]);
      plwidth(widths[i]);
      plline(n, drawn.x.data(), drawn.y.data());
      pllsty(1);
      plwidth(1);
    } else {
      options[i] = PL_LEGEND_SYMBOL;
      symbols[i] = kSymbols[point_sets++ % std::size(kSymbols)];
      if (!drawn.low.empty()) plerry(n, drawn.x.data(), drawn.low.data(), drawn.high.data());
      plschr(0, kSymbolScale);
      plstring(n, drawn.x.data(), drawn.y.data(), symbols[i]);
      plschr(0, 1);
    }
  }
  // Long labels ("fit: A = 0.0953 ± 0.0011, k = -1.23 ± 0.03") wrapped at their commas onto lines of
  // their own below the sample, so that the text stays legible beside the plot.
  std::vector<std::string> lines;
  std::vector<PLINT> entry_options, entry_colours, entry_styles, entry_symbol_numbers;
  std::vector<PLFLT> entry_widths, entry_scales;
  std::vector<const char*> entry_symbols;
  for (std::size_t i = 0; i < count; ++i) {
    const std::vector<std::string> wrapped = legend_lines(labels[i]);
    for (std::size_t j = 0; j < wrapped.size(); ++j) {
      lines.push_back(wrapped[j]);
      entry_options.push_back(j == 0 ? options[i] : PL_LEGEND_NONE);
      entry_colours.push_back(colours[i]);
      entry_styles.push_back(styles[i]);
      entry_symbol_numbers.push_back(symbol_numbers[i]);
      entry_widths.push_back(widths[i]);
      entry_scales.push_back(scales[i]);
      entry_symbols.push_back(symbols[i]);
    }
  }
  std::vector<const char*> entry_labels;
  for (const std::string& line : lines) entry_labels.push_back(line.c_str());
  // The legend's top-left corner just right of the plot area's top-right one, in the page's fractions;
  // its text smaller where the longest line would not fit beside the plot at 3/4 of the tick labels'.
  constexpr double kLegendGap = 0.02, kSampleWidth = 0.06, kTextOffset = 0.6;
  PLFLT default_height = 0, character_height = 0, page_left = 0, page_right = 0, page_bottom = 0, page_top = 0;
  plgchr(&default_height, &character_height);
  plgspa(&page_left, &page_right, &page_bottom, &page_top);
  const double character = character_height / (page_right - page_left);  // a character height across the page
  std::size_t longest = 0;
  for (const std::string& line : lines) longest = std::max(longest, characters(line));
  const double room = 1 - kFigureArea.right - 2 * kLegendGap - kSampleWidth * (kFigureArea.right - kFigureArea.left);
  const double text_scale =
      std::min(0.75, room / (character * (kTextOffset + 1 + kLetterWidth * static_cast<double>(longest))));
  plcol0(1);
  PLFLT legend_width = 0, legend_height = 0;
  pllegend(&legend_width, &legend_height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_SUBPAGE, kFigureArea.right + kLegendGap,
           1 - kFigureArea.top, kSampleWidth, 0, 1, 1, 0, 0, static_cast<PLINT>(lines.size()), entry_options.data(),
           kTextOffset, text_scale, 2.0, 0, entry_colours.data(), entry_labels.data(), nullptr, nullptr, nullptr, nullptr,
           entry_colours.data(), entry_styles.data(), entry_widths.data(), entry_colours.data(), entry_scales.data(),
           entry_symbol_numbers.data(), entry_symbols.data());
}

// A row per point as given (also those a log axis leaves out): its series, x, y, y's standard error and
// its name, the last two empty where it has none.
void write_figure_csv(const v1::Figure& figure, std::ostream& out) {
  out << "series," << csv_field(figure.x_axis()) << ',' << csv_field(figure.y_axis()) << ','
      << csv_field("standard error of " + figure.y_axis()) << ",point\n";
  for (const v1::FigureSeries& series : figure.series())
    for (int i = 0; i < series.x_size(); ++i)
      out << csv_field(series.label()) << ',' << number_text(series.x(i)) << ',' << number_text(series.y(i)) << ','
          << (series.y_error_size() != 0 ? number_text(series.y_error(i)) : "") << ','
          << (series.point_labels_size() != 0 ? csv_field(series.point_labels(i)) : "") << '\n';
}

// Draws into memory as the PNG would show it: RGB from the top-left row by row.
std::vector<unsigned char> render(int width, int height, const std::function<void()>& draw) {
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 255);
  plsdev("memcairo");
  plsmem(width, height, pixels.data());
  draw_stream(draw);
  return pixels;
}

}  // namespace

std::vector<std::filesystem::path> plot_field(const Field& field, const std::filesystem::path& stem) {
  check(field);
  return every_format(stem, [&] { draw_field(field); }, [&](std::ostream& out) { write_field_csv(field, out); });
}

std::vector<std::filesystem::path> plot_series(const Series& series, const std::filesystem::path& stem) {
  check(series);  // before a page is opened: a drawing that throws would leave PLplot's stream open
  return every_format(stem, [&] { draw_series(series); }, [&](std::ostream& out) { write_series_csv(series, out); });
}

std::vector<std::filesystem::path> plot_figure(const v1::Figure& figure, const std::filesystem::path& stem) {
  const FigureLayout layout = lay_out(figure);
  return every_format(stem, [&] { draw_figure(figure, layout); },
                      [&](std::ostream& out) { write_figure_csv(figure, out); });
}

void check_writable_directory(const std::filesystem::path& stem) {
  const std::filesystem::path directory = stem.has_parent_path() ? stem.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(directory, error))
    throw ClientError(ExitCode::bad_input,
                      "cannot write the figures " + stem.string() + "*: " + directory.string() +
                          (std::filesystem::exists(directory, error) ? " is not a directory" : " does not exist"));
  if (::access(directory.c_str(), W_OK | X_OK) != 0)
    throw ClientError(ExitCode::bad_input, "cannot write the figures " + stem.string() +
                                               "*: no permission to create files in " + directory.string());
}

double percentile(std::vector<double> values, double fraction) {
  if (values.empty()) throw std::invalid_argument("a percentile of no values");
  const double rank = std::clamp(fraction, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto below = static_cast<std::size_t>(std::floor(rank));
  const std::size_t above = std::min(below + 1, values.size() - 1);
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(below), values.end());
  const double low = values[below];
  // nth_element leaves the values above `below` after it, unsorted: the next one is their least.
  const double high =
      above == below ? low : *std::min_element(values.begin() + static_cast<std::ptrdiff_t>(above), values.end());
  return low + (rank - static_cast<double>(below)) * (high - low);
}

ColourRange colour_range(const Field& field) {
  constexpr double kLowest = 0.02, kHighest = 0.98;
  std::vector<double> steady;
  for (std::size_t i = 0; i < field.times.size(); ++i)
    if (field.times[i] >= field.steady_from)
      steady.insert(steady.end(), field.values.begin() + static_cast<std::ptrdiff_t>(i * field.slabs),
                    field.values.begin() + static_cast<std::ptrdiff_t>((i + 1) * field.slabs));
  const bool all = steady.empty() || field.steady_from <= field.times.front();
  const std::vector<double>& basis = all ? field.values : steady;
  ColourRange range{percentile(basis, kLowest), percentile(basis, kHighest),
                    all ? "2–98 % of all values" : "2–98 % of t ≥ " + three_digits(field.steady_from) + " s", false};
  range.diverging = field.is_signed && range.low < 0 && range.high > 0;
  if (range.diverging) {
    range.high = std::max(std::abs(range.low), std::abs(range.high));
    range.low = -range.high;
  }
  if (!(range.high > range.low)) {  // a uniform field: a range around its value
    const double half_width = range.low != 0 ? 0.5 * std::abs(range.low) : 1;
    range.low -= half_width;
    range.high += half_width;
  }
  return range;
}

int display_exponent(double largest_magnitude) {
  if (!(largest_magnitude > 0) || !std::isfinite(largest_magnitude) ||
      (largest_magnitude >= 0.01 && largest_magnitude < 1000))
    return 0;
  return 3 * static_cast<int>(std::floor(std::log10(largest_magnitude) / 3));
}

std::vector<std::string> legend_lines(const std::string& label) {
  std::vector<std::string> lines{""};
  std::size_t start = 0;
  while (start < label.size()) {
    const std::size_t comma = label.find(", ", start);
    const std::size_t end = comma == std::string::npos ? label.size() : comma + 1;
    const std::string part = label.substr(start, end - start);
    if (!lines.back().empty() && characters(lines.back()) + 1 + characters(part) > kLegendLine)
      lines.push_back(part);
    else
      lines.back() += (lines.back().empty() ? "" : " ") + part;
    start = comma == std::string::npos ? label.size() : comma + 2;
  }
  return lines;
}

std::vector<unsigned char> render_field(const Field& field, int width, int height) {
  check(field);
  return render(width, height, [&] { draw_field(field); });
}

std::vector<unsigned char> render_figure(const v1::Figure& figure, int width, int height) {
  const FigureLayout layout = lay_out(figure);
  return render(width, height, [&] { draw_figure(figure, layout); });
}

}  // namespace pipeflow::client
