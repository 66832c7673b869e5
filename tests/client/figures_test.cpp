// Figures: valid PNG and SVG files, and pixels that show a synthetic pattern where it was put (so that
// time runs left to right and z bottom to top, neither transposed nor flipped).
#include "figures.h"

#include <gtest/gtest.h>
#include <unistd.h>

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

}  // namespace
}  // namespace pipeflow::client
