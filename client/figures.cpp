#include "figures.h"

#include <plplot/plplot.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <stdexcept>

namespace pipeflow::client {
namespace {

constexpr int kWidth = 1000, kHeight = 600;

constexpr int kFirstSeriesColour = 2;  // cmap0: 0 is the background, 1 black, then kSeriesColours
constexpr int kSeriesColourCount = std::size(kSeriesColours);

// Black on white, the series' colours, and a blue -> white -> red colour map for the fields.
void set_colours() {
  plscolbg(255, 255, 255);
  plscol0(1, 0, 0, 0);
  for (int i = 0; i < kSeriesColourCount; ++i)
    plscol0(kFirstSeriesColour + i, kSeriesColours[i][0], kSeriesColours[i][1], kSeriesColours[i][2]);
  PLFLT position[] = {0.0, 0.5, 1.0};
  PLFLT red[] = {0.0, 1.0, 0.8}, green[] = {0.2, 1.0, 0.0}, blue[] = {0.8, 1.0, 0.0};
  plscmap1l(1, 3, position, red, green, blue, nullptr);
}

// Starts the stream whose device and page the caller has set, runs draw, and closes it.
void draw_stream(const std::function<void()>& draw) {
  set_colours();
  plinit();
  plcol0(1);
  draw();
  plend();
}

// Opens a PLplot stream on `device` (pngcairo, svgcairo), runs draw, and closes it.
void with_page(const char* device, const std::string& file, const std::function<void()>& draw) {
  plsdev(device);
  plsfnam(file.c_str());
  plspage(0, 0, kWidth, kHeight, 0, 0);
  draw_stream(draw);
}

std::vector<std::filesystem::path> both_formats(const std::filesystem::path& stem,
                                                const std::function<void()>& draw) {
  std::vector<std::filesystem::path> written;
  for (const auto& [device, extension] : {std::pair{"pngcairo", ".png"}, std::pair{"svgcairo", ".svg"}}) {
    std::filesystem::path file = stem;
    file += extension;
    with_page(device, file.string(), draw);
    written.push_back(file);
  }
  return written;
}

void check(const Field& field) {
  if (field.times.empty() || field.slabs == 0 || field.values.size() != field.times.size() * field.slabs ||
      !(field.length > 0))
    throw std::invalid_argument("the field '" + field.title + "' is empty or not times x slabs");
}

void draw_field(const Field& field) {
  const std::size_t samples = field.times.size();
  std::vector<PLFLT*> columns(samples);  // plimage takes [x][y]: time first, as the file
  std::vector<double> values = field.values;
  for (std::size_t i = 0; i < samples; ++i) columns[i] = &values[i * field.slabs];
  const auto [low, high] = std::minmax_element(values.begin(), values.end());
  const double t0 = field.times.front(), t1 = samples > 1 ? field.times.back() : t0 + 1e-9;
  const double zmin = *low, zmax = *high > *low ? *high : *low + 1;

  pladv(0);
  plvpor(kPlotArea.left, kPlotArea.right, kPlotArea.bottom, kPlotArea.top);
  plwind(t0, t1, 0, field.length);
  plimage(columns.data(), static_cast<PLINT>(samples), static_cast<PLINT>(field.slabs), t0, t1, 0, field.length,
          zmin, zmax, t0, t1, 0, field.length);
  plcol0(1);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab("t [s]", "z [m]", field.title.c_str());

  // The colour bar, right of the plot.
  PLFLT bar_width = 0, bar_height = 0;
  const char* label = field.unit.c_str();
  PLINT label_opts[] = {PL_COLORBAR_LABEL_RIGHT};
  const char* axis_opts[] = {"bcvtm"};
  PLINT sub_ticks[] = {0};
  PLFLT ticks[] = {0.0};
  PLINT n_values[] = {2};
  PLFLT range[] = {zmin, zmax};
  PLFLT* range_values[] = {range};
  plcolorbar(&bar_width, &bar_height, PL_COLORBAR_IMAGE | PL_COLORBAR_SHADE_LABEL, PL_POSITION_RIGHT, 0.03, 0, 0.04,
             kPlotArea.top - kPlotArea.bottom, 0, 1, 1, 0, 0, 0, 0, 1, &label_opts[0], &label, 1, axis_opts, ticks,
             sub_ticks, n_values, range_values);
}

void check(const Series& series) {
  if (series.times.empty() || series.times.size() != series.values.size())
    throw std::invalid_argument("the series '" + series.title + "' is empty or ragged");
}

void draw_series(const Series& series) {
  const auto [low, high] = std::minmax_element(series.values.begin(), series.values.end());
  const double margin = *high > *low ? 0.05 * (*high - *low) : 1;
  pladv(0);
  plvpor(kPlotArea.left, kPlotArea.right + 0.1, kPlotArea.bottom, kPlotArea.top);
  plwind(series.times.front(), series.times.back() > series.times.front() ? series.times.back() : series.times.front() + 1,
         *low - margin, *high + margin);
  plbox("bcnst", 0, 0, "bcnstv", 0, 0);
  pllab("t [s]", series.axis.c_str(), series.title.c_str());
  plcol0(9);  // blue
  plline(static_cast<PLINT>(series.times.size()), series.times.data(), series.values.data());
}

// A figure's series in the coordinates of its axes (log10 of the values on a log axis), without the
// points a log axis cannot show, and the window around them.
struct FigureLayout {
  struct Series {
    std::vector<double> x, y, low, high;  // low, high: the error bar's ends; empty without errors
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
    if (given.x_size() != given.y_size() || (given.y_error_size() != 0 && given.y_error_size() != given.y_size()))
      throw std::invalid_argument("the series '" + given.label() + "' of '" + figure.title() +
                                  "' is ragged: x, y and y_error differ in length");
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

void draw_figure(const v1::Figure& figure, const FigureLayout& layout) {
  pladv(0);
  plvpor(kFigureArea.left, kFigureArea.right, kFigureArea.bottom, kFigureArea.top);
  plwind(layout.x_min, layout.x_max, layout.y_min, layout.y_max);
  plcol0(1);
  // Tick labels of up to 5 digits (0.015) rather than a separate "(x10^-2)" beside the axis.
  plsxax(5, 0);
  plsyax(5, 0);
  plbox(figure.log_x() ? "bcnstl" : "bcnst", 0, 0, figure.log_y() ? "bcnstvl" : "bcnstv", 0, 0);
  pllab(figure.x_axis().c_str(), "", figure.title().c_str());
  // The y title clear of the tick labels, however wide they are.
  const double tick_labels = kDigitWidth * static_cast<double>(widest_tick_label(layout.y_min, layout.y_max, figure.log_y()));
  plmtex("l", kTickLabelGap + tick_labels + 1.0, 0.5, 0.5, figure.y_axis().c_str());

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
  // The legend's top-left corner just right of the plot area's top-right one, in the page's fractions;
  // its text smaller where the longest label would not fit beside the plot at 3/4 of the tick labels'.
  constexpr double kLegendGap = 0.02, kSampleWidth = 0.06, kTextOffset = 0.6;
  PLFLT default_height = 0, character_height = 0, page_left = 0, page_right = 0, page_bottom = 0, page_top = 0;
  plgchr(&default_height, &character_height);
  plgspa(&page_left, &page_right, &page_bottom, &page_top);
  const double character = character_height / (page_right - page_left);  // a character height across the page
  std::size_t longest = 0;
  for (const v1::FigureSeries& given : figure.series()) longest = std::max(longest, characters(given.label()));
  const double room = 1 - kFigureArea.right - 2 * kLegendGap - kSampleWidth * (kFigureArea.right - kFigureArea.left);
  const double text_scale =
      std::min(0.75, room / (character * (kTextOffset + 1 + kLetterWidth * static_cast<double>(longest))));
  plcol0(1);
  PLFLT legend_width = 0, legend_height = 0;
  pllegend(&legend_width, &legend_height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_LEFT | PL_POSITION_TOP | PL_POSITION_INSIDE | PL_POSITION_SUBPAGE, kFigureArea.right + kLegendGap,
           1 - kFigureArea.top, kSampleWidth, 0, 1, 1, 0, 0, static_cast<PLINT>(count), options.data(), kTextOffset,
           text_scale, 2.0, 0,
           colours.data(), labels.data(), nullptr, nullptr, nullptr, nullptr, colours.data(), styles.data(),
           widths.data(), colours.data(), scales.data(), symbol_numbers.data(), symbols.data());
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
  return both_formats(stem, [&] { draw_field(field); });
}

std::vector<std::filesystem::path> plot_series(const Series& series, const std::filesystem::path& stem) {
  check(series);  // before a page is opened: a drawing that throws would leave PLplot's stream open
  return both_formats(stem, [&] { draw_series(series); });
}

std::vector<std::filesystem::path> plot_figure(const v1::Figure& figure, const std::filesystem::path& stem) {
  const FigureLayout layout = lay_out(figure);
  return both_formats(stem, [&] { draw_figure(figure, layout); });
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
