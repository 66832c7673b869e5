#pragma once
// Figures with PLplot: the spatio-temporal diagram of a t x z field (the paper's Figs. 1b and 1c) and a
// time series, each written as PNG and SVG.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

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

// The field drawn into memory, RGB, 3 bytes a pixel from the top-left row by row: what the PNG shows,
// for tests to look at pixels. The plot area spans kPlotArea of the width and height.
std::vector<unsigned char> render_field(const Field& field, int width, int height);
struct PlotArea {
  double left, right, bottom, top;  // fractions of the page, from the bottom-left corner
};
inline constexpr PlotArea kPlotArea{0.10, 0.80, 0.12, 0.90};

}  // namespace pipeflow::client
