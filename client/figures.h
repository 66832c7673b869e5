#pragma once
// Figures with PLplot: the spatio-temporal diagram of a t x z field (the paper's Figs. 1b and 1c), a
// time series, and a figure of points and curves (a fit beside the rows), each written as PNG and SVG.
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
  std::string title;           // "packing fraction phi(t, z)"
  std::string unit;            // of the values, for the colour bar
};

struct Series {
  std::vector<double> times, values;
  std::string title, axis;  // the value axis' label with its unit
};

// Writes `stem`.png and `stem`.svg; returns their paths. Throws std::invalid_argument for an empty or
// ragged field.
std::vector<std::filesystem::path> plot_field(const Field& field, const std::filesystem::path& stem);
std::vector<std::filesystem::path> plot_series(const Series& series, const std::filesystem::path& stem);
// Points with error bars and curves, each series in its own colour (the series of a group in one), each
// curve in its own line style, with a legend right of the plot. On a log axis values <= 0 are left out. Throws
// std::invalid_argument for a ragged series (x, y and y_error of different lengths) or nothing to draw.
std::vector<std::filesystem::path> plot_figure(const v1::Figure& figure, const std::filesystem::path& stem);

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

}  // namespace pipeflow::client
