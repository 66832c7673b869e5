#pragma once
// Figures with PLplot: the spatio-temporal diagram of a t x z field (the paper's Figs. 1b and 1c), a
// time series, and a figure of points and curves (a fit beside the rows). Each is written as PNG, SVG
// and PDF, with its data as CSV beside them so that it can be drawn again elsewhere.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeflow/v1/service.pb.h"

namespace pipeflow::client {

// A t x z field as the run file holds it: one row of `slabs` values per sample, z from 0 to length.
struct Field {
  std::vector<double> times;   // s, one per row
  std::vector<double> values;  // row-major, times.size() x slabs
  std::size_t slabs = 0;
  double length = 0;           // m
  std::string title;           // PLplot text: "packing fraction #gf(t, z)"
  std::string symbol;          // PLplot text, for the colour bar: "#gf"
  std::string name;            // plain text, for the CSV's header: "phi"
  std::string unit;            // SI, for the colour bar and the CSV; empty for a pure number
  // The statistics' start (measure.settle_time): the colours span the values from it on, so that the
  // steady flow rather than the free fall after the startup sets them.
  double steady_from = 0;  // s
  // A quantity of either sign (a flux, downwards positive): where the colours' range holds values of
  // both signs it is made symmetric about 0, in a diverging colour map; else, as for every other field, it
  // is drawn in a sequential one.
  bool is_signed = false;
};

struct Series {
  std::vector<double> times, values;
  std::string title;
  std::string symbol, name, unit;  // as Field's
  double steady_from = 0;          // s, marked by a dashed line; 0: not marked
};

// Writes `stem`.png, .svg, .pdf and .csv; returns their paths in that order. The CSV of a field has a
// row per sample, its time and then the value of each slab (a column per slab centre); that of a series
// a row per sample; that of a figure a row per point: its series' label, x, y, y's standard error and
// its name. Throws std::invalid_argument for an empty or ragged field, and ClientError (bad_input)
// where the stem's directory is not a writable directory, before any file is opened.
std::vector<std::filesystem::path> plot_field(const Field& field, const std::filesystem::path& stem);
std::vector<std::filesystem::path> plot_series(const Series& series, const std::filesystem::path& stem);
// Points with error bars and curves, each series in its own colour (the series of a group in one), each
// curve in its own line style, with a legend right of the plot; points with names (point_labels) have
// them written beside them. On a log axis values <= 0 are left out. Throws std::invalid_argument for a
// ragged series (x, y, y_error and point_labels of different lengths) or nothing to draw.
std::vector<std::filesystem::path> plot_figure(const v1::Figure& figure, const std::filesystem::path& stem);

// Throws ClientError (bad_input) unless the directory of `stem` (".": the working directory) exists
// and this process may create files in it: PLplot would otherwise abort the whole program.
void check_writable_directory(const std::filesystem::path& stem);

// The colours of a field: the 2nd and 98th percentiles of its values from steady_from on (of all of
// them when no sample is that late), symmetric about 0 for a signed field whose range holds both signs.
// Values beyond are drawn in the colours of the ends. `basis` says which values, for the colour bar:
// "2–98 % of t ≥ 1.2 s".
struct ColourRange {
  double low, high;
  std::string basis;
  bool diverging;  // of both signs, centred on 0
};
ColourRange colour_range(const Field& field);
// The value below which `fraction` of `values` lie, interpolated linearly between the sorted values
// (numpy's default). Throws std::invalid_argument for no values.
double percentile(std::vector<double> values, double fraction);
// The power of ten an axis' values are shown in, so that its tick labels stay short: 0 for a largest
// magnitude in [0.01, 1000), else a multiple of 3 that brings it into [1, 1000) (2.2e-5 J: -6).
int display_exponent(double largest_magnitude);

// The field drawn into memory, RGB, 3 bytes a pixel from the top-left row by row: what the PNG shows,
// for tests to look at pixels. The plot area spans kPlotArea of the width and height.
std::vector<unsigned char> render_field(const Field& field, int width, int height);
struct PlotArea {
  double left, right, bottom, top;  // fractions of the page, from the bottom-left corner
};
inline constexpr PlotArea kPlotArea{0.10, 0.80, 0.12, 0.90};

// The same for a figure, whose plot area spans kFigureArea (the legend is right of it). Its window is
// the data's range (of log10 of the values on a log axis) and 5 % of it beyond each end; a log axis
// whose window holds no power of ten is widened to whole decades, so that it has labels.
std::vector<unsigned char> render_figure(const v1::Figure& figure, int width, int height);
inline constexpr PlotArea kFigureArea{0.12, 0.62, 0.12, 0.90};
// The series' colours in order, RGB; then they repeat.
inline constexpr unsigned char kSeriesColours[][3] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44}, {255, 127, 14},
                                                     {148, 103, 189}, {140, 86, 75}, {23, 190, 207}};
// The colour of the points' names, RGB.
inline constexpr unsigned char kNameGrey[3] = {110, 110, 110};
// A legend's label in lines of up to kLegendLine characters, broken after its commas ("fit: A = 1.45 ±
// 0.17," and "k = 1.05 ± 0.25"); a part without a comma stays whole however long.
inline constexpr std::size_t kLegendLine = 30;
std::vector<std::string> legend_lines(const std::string& label);
// The ends of the colour maps, RGB: the sequential one (viridis) from low to high, and the diverging
// one from its most negative through white at 0 to its most positive.
inline constexpr unsigned char kSequentialLow[3] = {68, 1, 84}, kSequentialHigh[3] = {253, 231, 37};
inline constexpr unsigned char kDivergingLow[3] = {33, 102, 172}, kDivergingHigh[3] = {178, 24, 43};

}  // namespace pipeflow::client
