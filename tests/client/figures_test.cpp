// Figures: valid PNG and SVG files, and pixels that show a synthetic pattern where it was put (so that
// time runs left to right and z bottom to top, neither transposed nor flipped).
#include "figures.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>

namespace pipeflow::client {
namespace {

constexpr int kWidth = 800, kHeight = 500;

// 200 samples over t in [0, 1] s, 50 slabs over z in [0, 0.1] m, 1 where `on` holds and 0 elsewhere.
Field pattern(const std::function<bool(double t, double z)>& on) {
  Field field;
  field.slabs = 50;
  field.length = 0.1;
  field.title = "pattern";
  field.unit = "-";
  for (int i = 0; i < 200; ++i) {
    const double t = i / 199.0;
    field.times.push_back(t);
    for (std::size_t k = 0; k < field.slabs; ++k)
      field.values.push_back(on(t, (static_cast<double>(k) + 0.5) * field.length / field.slabs) ? 1.0 : 0.0);
  }
  return field;
}

struct Rgb {
  int r, g, b;
};

// The pixel of the plot area at time t and height z.
Rgb pixel_at(const std::vector<unsigned char>& pixels, double t, double z) {
  const double x = kWidth * (kPlotArea.left + (kPlotArea.right - kPlotArea.left) * t);
  const double y = kHeight * (1 - (kPlotArea.bottom + (kPlotArea.top - kPlotArea.bottom) * z / 0.1));
  const std::size_t at = (static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x)) * 3;
  return {pixels[at], pixels[at + 1], pixels[at + 2]};
}

// The colour map runs from blue (lowest) through white to red (highest).
bool is_high(Rgb c) { return c.r > 150 && c.b < 80; }
bool is_low(Rgb c) { return c.b > 150 && c.r < 80; }

TEST(Figures, ABandInTimeIsWhereItWasPut) {
  const auto pixels = render_field(pattern([](double t, double) { return t > 0.4 && t < 0.6; }), kWidth, kHeight);
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.5, 0.05)));
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.45, 0.09)));
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.2, 0.05)));
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.8, 0.05)));
}

TEST(Figures, ABandInHeightIsWhereItWasPut) {
  const auto pixels = render_field(pattern([](double, double z) { return z > 0.07 && z < 0.09; }), kWidth, kHeight);
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.5, 0.08)));
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.5, 0.02)));
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.5, 0.05)));
}

TEST(Figures, AFallingStripeFallsLeftToRight) {
  // A plug moving down at 0.1 m/s: z = 0.1 - 0.1 t.
  const auto pixels =
      render_field(pattern([](double t, double z) { return std::abs(z - (0.1 - 0.1 * t)) < 0.01; }), kWidth, kHeight);
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.2, 0.08)));
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.7, 0.03)));
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.2, 0.03)));
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.7, 0.08)));
}

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Figures, WritesPngAndSvg) {
  const std::filesystem::path stem = std::filesystem::temp_directory_path() / ("pipeflow-figure-" + std::to_string(getpid()));
  const auto field_files = plot_field(pattern([](double t, double) { return t > 0.5; }), stem.string() + "-field");
  Series series{{0, 0.5, 1}, {0, 2, 1}, "energy", "E [J]"};
  const auto series_files = plot_series(series, stem.string() + "-series");
  for (const auto* files : {&field_files, &series_files}) {
    ASSERT_EQ(files->size(), 2u);
    const std::string png = read_file(files->at(0)), svg = read_file(files->at(1));
    EXPECT_EQ(files->at(0).extension(), ".png");
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    EXPECT_GT(png.size(), 1000u);
    EXPECT_NE(svg.find("<svg"), std::string::npos);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    for (const auto& file : *files) std::filesystem::remove(file);
  }
}

TEST(Figures, RefuseAnEmptyOrRaggedField) {
  Field empty;
  EXPECT_THROW(render_field(empty, kWidth, kHeight), std::invalid_argument);
  Field ragged = pattern([](double, double) { return false; });
  ragged.values.pop_back();
  EXPECT_THROW(plot_field(ragged, "unused"), std::invalid_argument);
  EXPECT_THROW(plot_series(Series{{0, 1}, {0}, "ragged", "-"}, "unused"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists("unused.png")) << "refused before any file is opened";
}

v1::FigureSeries figure_series(const std::string& label, bool curve, std::vector<double> x, std::vector<double> y,
                               std::vector<double> y_error = {}) {
  v1::FigureSeries series;
  series.set_label(label);
  series.set_curve(curve);
  series.mutable_x()->Add(x.begin(), x.end());
  series.mutable_y()->Add(y.begin(), y.end());
  series.mutable_y_error()->Add(y_error.begin(), y_error.end());
  return series;
}

// A law and points on it: y = 10^x for x in [0, 2] (a line on a log y axis), the points with errors.
v1::Figure law_and_points(bool log_y) {
  v1::Figure figure;
  figure.set_title("Q₀(D)");
  figure.set_x_axis("D [mm]");
  figure.set_y_axis("Q₀ [kg/s]");
  figure.set_log_y(log_y);
  std::vector<double> x, y;
  for (int i = 0; i <= 100; ++i) {
    x.push_back(i / 50.0);
    y.push_back(std::pow(10, x.back()));
  }
  *figure.add_series() = figure_series("fit: A = 1.09", true, x, y);
  *figure.add_series() = figure_series("observed", false, {0.5, 1.5}, {std::pow(10, 0.5), std::pow(10, 1.5)}, {0.5, 5});
  return figure;
}

// The pixel at fractions (u, v) of the figure's plot area from its bottom-left corner.
Rgb figure_pixel(const std::vector<unsigned char>& pixels, double u, double v) {
  const double x = kWidth * (kFigureArea.left + (kFigureArea.right - kFigureArea.left) * u);
  const double y = kHeight * (1 - (kFigureArea.bottom + (kFigureArea.top - kFigureArea.bottom) * v));
  const std::size_t at = (static_cast<std::size_t>(y) * kWidth + static_cast<std::size_t>(x)) * 3;
  return {pixels[at], pixels[at + 1], pixels[at + 2]};
}

// Whether some pixel within 3 px of (u, v) has the first series' colour.
bool first_colour_near(const std::vector<unsigned char>& pixels, double u, double v) {
  const auto& [r, g, b] = kSeriesColours[0];
  for (int dx = -3; dx <= 3; ++dx)
    for (int dy = -3; dy <= 3; ++dy) {
      const Rgb c = figure_pixel(pixels, u + dx / (kWidth * (kFigureArea.right - kFigureArea.left)),
                                 v + dy / (kHeight * (kFigureArea.top - kFigureArea.bottom)));
      if (std::abs(c.r - r) < 40 && std::abs(c.g - g) < 40 && std::abs(c.b - b) < 40) return true;
    }
  return false;
}

TEST(Figures, ACurveOnALogAxisIsALineThroughTheWindowsCentre) {
  v1::Figure figure = law_and_points(true);
  // A value a log axis cannot show is left out, not drawn at -infinity.
  figure.mutable_series(0)->add_x(1);
  figure.mutable_series(0)->add_y(0);
  const auto pixels = render_figure(figure, kWidth, kHeight);
  // The window is the data's range and 5 % beyond each end on both axes, so 10^x runs corner to corner.
  EXPECT_TRUE(first_colour_near(pixels, 0.5, 0.5));
  EXPECT_TRUE(first_colour_near(pixels, 0.25, 0.25));
  EXPECT_TRUE(first_colour_near(pixels, 0.75, 0.75));
  EXPECT_FALSE(first_colour_near(pixels, 0.75, 0.25));
  EXPECT_FALSE(first_colour_near(pixels, 0.25, 0.75));
  // On a linear axis the same curve bends: at x = 1 it is at 10, well below the middle.
  const auto linear = render_figure(law_and_points(false), kWidth, kHeight);
  EXPECT_FALSE(first_colour_near(linear, 0.5, 0.5));
}

TEST(Figures, AFigureWritesPngAndSvgAndRefusesRaggedSeries) {
  const std::filesystem::path stem = std::filesystem::temp_directory_path() / ("pipeflow-fit-" + std::to_string(getpid()));
  const auto files = plot_figure(law_and_points(false), stem);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(read_file(files[0]).substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const std::string svg = read_file(files[1]);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  for (const auto& file : files) std::filesystem::remove(file);

  v1::Figure ragged = law_and_points(false);
  ragged.mutable_series(1)->add_x(3);
  EXPECT_THROW(plot_figure(ragged, "unused"), std::invalid_argument);
  ragged = law_and_points(false);
  ragged.mutable_series(1)->add_y_error(1);
  EXPECT_THROW(plot_figure(ragged, "unused"), std::invalid_argument);
  v1::Figure nothing_to_draw;
  nothing_to_draw.set_log_y(true);
  *nothing_to_draw.add_series() = figure_series("zero", true, {1, 2}, {0, -1});
  EXPECT_THROW(render_figure(nothing_to_draw, kWidth, kHeight), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists("unused.png")) << "refused before any file is opened";
}

}  // namespace
}  // namespace pipeflow::client
