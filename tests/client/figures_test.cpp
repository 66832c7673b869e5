// Figures: valid PNG, SVG and PDF files with their data as CSV, pixels that show a synthetic pattern
// where it was put (so that time runs left to right and z bottom to top, neither transposed nor
// flipped), colours set by the steady window, and the numbers behind them.
#include "figures.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "errors.h"
#include "support/test_support.h"

namespace pipeflow::client {
namespace {

constexpr int kWidth = 800, kHeight = 500;

// 200 samples over t in [0, 1] s, 50 slabs over z in [0, 0.1] m, 1 where `on` holds and 0 elsewhere.
Field pattern(const std::function<bool(double t, double z)>& on) {
  Field field;
  field.slabs = 50;
  field.length = 0.1;
  field.title = "pattern";
  field.symbol = field.name = "p";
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

bool near(Rgb c, const unsigned char (&rgb)[3]) {
  return std::abs(c.r - rgb[0]) < 30 && std::abs(c.g - rgb[1]) < 30 && std::abs(c.b - rgb[2]) < 30;
}
// The sequential colour map runs from dark violet (lowest) to yellow (highest).
bool is_high(Rgb c) { return near(c, kSequentialHigh); }
bool is_low(Rgb c) { return near(c, kSequentialLow); }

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

// The rows of a CSV file, each split at its commas (the tests' fields hold no quoted commas).
std::vector<std::vector<std::string>> csv_rows(const std::filesystem::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(read_file(path));
  for (std::string line; std::getline(lines, line);) {
    std::vector<std::string>& row = rows.emplace_back();
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) row.push_back(field);
    if (line.ends_with(',')) row.emplace_back();
  }
  return rows;
}

void expect_png_svg_pdf_csv(const std::vector<std::filesystem::path>& files, const std::filesystem::path& stem) {
  ASSERT_EQ(files.size(), 4u);
  const std::vector<std::string> extensions{".png", ".svg", ".pdf", ".csv"};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(files[i], stem.string() + extensions[i]);
  const std::string png = read_file(files[0]), svg = read_file(files[1]), pdf = read_file(files[2]);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(png.size(), 1000u);
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
}

TEST(Figures, AFieldAndASeriesWritePngSvgPdfAndTheirDataAsCsv) {
  const testing::ScratchDir dir;
  Field field = pattern([](double t, double) { return t > 0.5; });
  field.values[7] = 0.1 + 0.2;  // a value that only the shortest exact text reads back as itself
  field.unit = "kg/s";
  const auto field_files = plot_field(field, dir / "field");
  expect_png_svg_pdf_csv(field_files, dir / "field");
  const auto rows = csv_rows(field_files[3]);
  ASSERT_EQ(rows.size(), field.times.size() + 1);
  ASSERT_EQ(rows[0].size(), field.slabs + 1);
  EXPECT_EQ(rows[0][0], "t [s]");
  EXPECT_EQ(rows[0][1], "p [kg/s] at z = 0.001 m");  // the first slab's centre
  EXPECT_EQ(rows[0][50], "p [kg/s] at z = 0.099 m");
  for (std::size_t i = 0; i < field.times.size(); ++i) {
    ASSERT_EQ(rows[i + 1].size(), field.slabs + 1);
    EXPECT_EQ(std::stod(rows[i + 1][0]), field.times[i]);
    for (std::size_t k = 0; k < field.slabs; ++k)
      ASSERT_EQ(std::stod(rows[i + 1][k + 1]), field.values[i * field.slabs + k]) << "row " << i << ", slab " << k;
  }

  Series series{{0, 0.5, 1}, {0, 2e-5, 1e-5}, "energy", "E#dkin#u", "E_kin", "J", 0.4};
  const auto series_files = plot_series(series, dir / "series");
  expect_png_svg_pdf_csv(series_files, dir / "series");
  EXPECT_EQ(read_file(series_files[3]), "t [s],E_kin [J]\n0,0\n0.5,2e-05\n1,1e-05\n");
}

TEST(Figures, AnOutputDirectoryThatIsNotThereIsAClearErrorNotAnAbort) {
  const testing::ScratchDir dir;
  const Field field = pattern([](double t, double) { return t > 0.5; });
  try {
    plot_field(field, dir / "missing" / "x");
    FAIL() << "plotted into a directory that is not there";
  } catch (const ClientError& e) {
    EXPECT_EQ(e.exit_code(), ExitCode::bad_input);
    EXPECT_NE(std::string(e.what()).find((dir / "missing").string() + " does not exist"), std::string::npos)
        << e.what();
  }
  const auto file = dir.write("file", "");
  try {
    check_writable_directory(file / "x");  // a file where the directory should be
    FAIL() << "a file taken for a directory";
  } catch (const ClientError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + " is not a directory"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check_writable_directory(dir / "x"));
  EXPECT_NO_THROW(check_writable_directory("x"));  // the working directory
  EXPECT_FALSE(std::filesystem::exists(dir / "missing"));
}

TEST(Figures, RefuseAnEmptyOrRaggedField) {
  Field empty;
  EXPECT_THROW(render_field(empty, kWidth, kHeight), std::invalid_argument);
  Field ragged = pattern([](double, double) { return false; });
  ragged.values.pop_back();
  EXPECT_THROW(plot_field(ragged, "unused"), std::invalid_argument);
  EXPECT_THROW(plot_series(Series{{0, 1}, {0}, "ragged", "-", "-", "", 0}, "unused"), std::invalid_argument);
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
  *figure.add_series() = figure_series("fit: A = 1.09, k = 0.59", true, x, y);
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

TEST(Figures, AFigureWritesPngSvgPdfAndItsPointsAsCsvAndRefusesRaggedSeries) {
  const testing::ScratchDir dir;
  v1::Figure figure = law_and_points(false);
  figure.mutable_series(1)->add_point_labels("dt = T_col/30");
  figure.mutable_series(1)->add_point_labels("skin 1 d");
  const auto files = plot_figure(figure, dir / "fit");
  expect_png_svg_pdf_csv(files, dir / "fit");
  const std::string csv = read_file(files[3]);
  // A row per point as given, its labels quoted where they hold a comma; the curve's 101 points first.
  EXPECT_TRUE(csv.starts_with("series,D [mm],Q₀ [kg/s],standard error of Q₀ [kg/s],point\n\"fit: A = 1.09, k = 0.59\",0,1,,\n"))
      << csv.substr(0, 200);
  EXPECT_TRUE(csv.ends_with("observed,0.5,3.1622776601683795,0.5,dt = T_col/30\nobserved,1.5,31.622776601683793,5,skin 1 d\n"))
      << csv.substr(csv.size() - 200);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 101 + 2);

  v1::Figure ragged = law_and_points(false);
  ragged.mutable_series(1)->add_x(3);
  EXPECT_THROW(plot_figure(ragged, "unused"), std::invalid_argument);
  ragged = law_and_points(false);
  ragged.mutable_series(1)->add_y_error(1);
  EXPECT_THROW(plot_figure(ragged, "unused"), std::invalid_argument);
  ragged = law_and_points(false);
  ragged.mutable_series(1)->add_point_labels("one name for two points");
  EXPECT_THROW(plot_figure(ragged, "unused"), std::invalid_argument);
  v1::Figure nothing_to_draw;
  nothing_to_draw.set_log_y(true);
  *nothing_to_draw.add_series() = figure_series("zero", true, {1, 2}, {0, -1});
  EXPECT_THROW(render_figure(nothing_to_draw, kWidth, kHeight), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists("unused.png")) << "refused before any file is opened";
}

TEST(Figures, LongLegendLabelsWrapAtTheirCommas) {
  EXPECT_EQ(legend_lines("observed"), std::vector<std::string>{"observed"});
  EXPECT_EQ(legend_lines("fit: A = 0.09533 ± 0.00011, k = -1.2327 ± 0.0030"),
            (std::vector<std::string>{"fit: A = 0.09533 ± 0.00011,", "k = -1.2327 ± 0.0030"}));
  // Parts are joined while the line stays within kLegendLine characters (± counts as one).
  EXPECT_EQ(legend_lines("paper: A = 4.2, k = 1.13, B = 1.05"),
            (std::vector<std::string>{"paper: A = 4.2, k = 1.13,", "B = 1.05"}));
  const std::string no_comma(40, 'x');
  EXPECT_EQ(legend_lines(no_comma), std::vector<std::string>{no_comma});
}

// Pixels of the points' grey in the figure's column at fraction u of its plot area's width.
int grey_pixels_at(const std::vector<unsigned char>& pixels, double u) {
  int count = 0;
  for (int dx = -4; dx <= 4; ++dx)
    for (double v = 0; v < 1; v += 0.002) {
      const Rgb c = figure_pixel(pixels, u + dx / (kWidth * (kFigureArea.right - kFigureArea.left)), v);
      count += near(c, kNameGrey) ? 1 : 0;
    }
  return count;
}

TEST(Figures, NamedPointsHaveTheirNameAlongTheirX) {
  v1::Figure figure;
  figure.set_log_x(true);
  figure.set_log_y(true);
  *figure.add_series() = figure_series("error of a", false, {1, 10}, {1e-3, 1e-5});
  *figure.add_series() = figure_series("error of b", false, {1, 10}, {1e-1, 1e-4});
  const auto unnamed = render_figure(figure, kWidth, kHeight);
  for (auto& series : *figure.mutable_series()) {
    series.add_point_labels("cheap setting");
    series.add_point_labels("dear setting");
  }
  const auto named = render_figure(figure, kWidth, kHeight);
  // x = 1 and 10 lie 5 % of the window in from each end.
  const double cheap = 0.05 / 1.1, dear = 1.05 / 1.1;
  // (Anti-aliased edges of the black ticks are grey too: the names are what the two pages differ in.)
  EXPECT_GT(grey_pixels_at(named, cheap), grey_pixels_at(unnamed, cheap) + 20);
  EXPECT_GT(grey_pixels_at(named, dear), grey_pixels_at(unnamed, dear) + 20);
  EXPECT_EQ(grey_pixels_at(named, 0.5), grey_pixels_at(unnamed, 0.5)) << "nothing named between them";
}

TEST(Figures, PercentilesInterpolateBetweenTheSortedValues) {
  std::vector<double> hundred_and_one;
  for (int i = 100; i >= 0; --i) hundred_and_one.push_back(i);  // unsorted on purpose
  EXPECT_DOUBLE_EQ(percentile(hundred_and_one, 0.02), 2);
  EXPECT_DOUBLE_EQ(percentile(hundred_and_one, 0.98), 98);
  EXPECT_DOUBLE_EQ(percentile({10, 0}, 0.25), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4}, 0.5), 4);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2}, 0), 1);
  EXPECT_DOUBLE_EQ(percentile({3, 1, 2}, 1), 3);
  EXPECT_THROW(percentile({}, 0.5), std::invalid_argument);
}

// 100 samples over t in [0, 1) s: 1000 (a free fall's peak) before t = 0.3 s, then slab k holds k / 49.
Field free_fall_then_steady() {
  Field field;
  field.slabs = 50;
  field.length = 0.1;
  field.symbol = field.name = "p";
  field.steady_from = 0.3;
  for (int i = 0; i < 100; ++i) {
    field.times.push_back(i / 100.0);
    for (std::size_t k = 0; k < field.slabs; ++k) field.values.push_back(i < 30 ? 1000 : static_cast<double>(k) / 49);
  }
  return field;
}

TEST(Figures, TheColoursSpanTheSteadyWindowNotTheFreeFall) {
  const Field field = free_fall_then_steady();
  const ColourRange range = colour_range(field);
  // The 2nd and 98th percentiles of k / 49 over the slabs, as numpy gives them.
  EXPECT_NEAR(range.low, 0.02, 1e-12);
  EXPECT_NEAR(range.high, 0.98, 1e-12);
  EXPECT_EQ(range.basis, "2–98 % of t ≥ 0.3 s");
  // On the page the steady window runs from the map's low end at the bottom to its high end at the top;
  // with the peak setting the scale, it would all be dark.
  const auto pixels = render_field(field, kWidth, kHeight);
  EXPECT_TRUE(is_low(pixel_at(pixels, 0.7, 0.001)));
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.7, 0.099)));
  EXPECT_FALSE(is_low(pixel_at(pixels, 0.7, 0.07)));
  EXPECT_TRUE(is_high(pixel_at(pixels, 0.1, 0.02))) << "the peak saturates at the high end";

  Field no_steady_sample = field;
  no_steady_sample.steady_from = 2;  // the run ended before its statistics began
  EXPECT_EQ(colour_range(no_steady_sample).basis, "2–98 % of all values");
  EXPECT_DOUBLE_EQ(colour_range(no_steady_sample).high, 1000);
}

TEST(Figures, ASignedFieldIsCentredOnZeroInADivergingMap) {
  Field field = free_fall_then_steady();
  for (double& value : field.values) value = value > 1 ? value : value - 0.25;  // -0.25 to 0.75 when steady
  field.is_signed = true;
  const ColourRange range = colour_range(field);
  EXPECT_TRUE(range.diverging);
  EXPECT_NEAR(range.high, 0.73, 1e-12);
  EXPECT_NEAR(range.low, -0.73, 1e-12);
  const auto pixels = render_field(field, kWidth, kHeight);
  EXPECT_TRUE(near(pixel_at(pixels, 0.7, 0.099), kDivergingHigh));
  const Rgb at_zero = pixel_at(pixels, 0.7, 0.025);  // slab 12: 12/49 - 0.25 = -0.005
  EXPECT_GT(std::min({at_zero.r, at_zero.g, at_zero.b}), 220) << "white at 0";

  // A signed quantity of one sign over its range (a flux that is downwards throughout) is sequential.
  Field downwards = free_fall_then_steady();
  downwards.is_signed = true;
  EXPECT_FALSE(colour_range(downwards).diverging);
  EXPECT_NEAR(colour_range(downwards).low, 0.02, 1e-12);
  EXPECT_TRUE(is_low(pixel_at(render_field(downwards, kWidth, kHeight), 0.7, 0.001)));

  Field uniform = field;
  std::fill(uniform.values.begin(), uniform.values.end(), 0.0);
  EXPECT_LT(colour_range(uniform).low, colour_range(uniform).high);
}

TEST(Figures, TickLabelsStayShortInAPowerOfTenThatIsAMultipleOfThree) {
  EXPECT_EQ(display_exponent(0.6), 0);    // a packing fraction as it is
  EXPECT_EQ(display_exponent(0.012), 0);  // kg/s: 0.002, 0.004, ...
  EXPECT_EQ(display_exponent(999), 0);
  EXPECT_EQ(display_exponent(2.2e-5), -6);
  EXPECT_EQ(display_exponent(0.005), -3);
  EXPECT_EQ(display_exponent(5e4), 3);
  EXPECT_EQ(display_exponent(0), 0);
}

}  // namespace
}  // namespace pipeflow::client
