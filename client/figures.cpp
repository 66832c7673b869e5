#include "figures.h"

#include <plplot/plplot.h>

#include <algorithm>
#include <functional>
#include <stdexcept>

namespace pipeflow::client {
namespace {

constexpr int kWidth = 1000, kHeight = 600;

// Black on white, and a blue -> white -> red colour map for the fields.
void set_colours() {
  plscolbg(255, 255, 255);
  plscol0(1, 0, 0, 0);
  PLFLT position[] = {0.0, 0.5, 1.0};
  PLFLT red[] = {0.0, 1.0, 0.8}, green[] = {0.2, 1.0, 0.0}, blue[] = {0.8, 1.0, 0.0};
  plscmap1l(1, 3, position, red, green, blue, nullptr);
}

// Opens a PLplot stream on `device` (pngcairo, svgcairo), runs draw, and closes it.
void with_page(const char* device, const std::string& file, const std::function<void()>& draw) {
  plsdev(device);
  plsfnam(file.c_str());
  plspage(0, 0, kWidth, kHeight, 0, 0);
  set_colours();
  plinit();
  plcol0(1);
  draw();
  plend();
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

}  // namespace

std::vector<std::filesystem::path> plot_field(const Field& field, const std::filesystem::path& stem) {
  check(field);
  return both_formats(stem, [&] { draw_field(field); });
}

std::vector<std::filesystem::path> plot_series(const Series& series, const std::filesystem::path& stem) {
  check(series);  // before a page is opened: a drawing that throws would leave PLplot's stream open
  return both_formats(stem, [&] { draw_series(series); });
}

std::vector<unsigned char> render_field(const Field& field, int width, int height) {
  check(field);
  std::vector<unsigned char> pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3, 255);
  plsdev("memcairo");
  plsmem(width, height, pixels.data());
  set_colours();
  plinit();
  plcol0(1);
  draw_field(field);
  plend();
  return pixels;
}

}  // namespace pipeflow::client
