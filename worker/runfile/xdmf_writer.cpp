#include "runfile/xdmf_writer.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "common/text_file.h"
#include "runfile/h5md_format.h"
#include "runfile/run_file.h"

namespace pipeflow::runfile {

namespace {
// The wall is drawn as a prism of this many sides, whose faces lie within 1 - cos(pi/64) = 0.12 % of
// the wall's radius.
constexpr int kWallSides = 64;

// The shortest text that reads back as the same double.
std::string number(double value) {
  char buffer[32];
  return {buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr};
}

std::string escaped(std::string_view text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string dimensions(const std::vector<std::uint64_t>& shape) {
  std::string text;
  for (const std::uint64_t n : shape) {
    if (!text.empty()) text += ' ';
    text += std::to_string(n);
  }
  return text;
}

// XDMF text for one run file, named in it by `h5_name`: a file name, relative to the XDMF's directory.
class XdmfText {
 public:
  explicit XdmfText(std::string h5_name) : h5_name_(escaped(h5_name)) {}

  std::string str() const { return out_.str(); }
  void line(const std::string& text) { out_ << std::string(2 * depth_, ' ') << text << '\n'; }
  void open(const std::string& tag) {
    line("<" + tag + ">");
    ++depth_;
  }
  void close(const std::string& element) {
    --depth_;
    line("</" + element + ">");
  }

  // A whole dataset of the run file.
  void dataset(const std::string& path, const std::vector<std::uint64_t>& shape) {
    line("<DataItem Dimensions=\"" + dimensions(shape) + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" +
         h5_name_ + ":/" + path + "</DataItem>");
  }
  // Row `row` of a time series of `rows` x [N,3]: start, stride and count along each of its three axes.
  void snapshot(const std::string& path, std::uint64_t row, std::uint64_t rows, std::uint64_t n) {
    open("DataItem ItemType=\"HyperSlab\" Dimensions=\"" + dimensions({n, 3}) + "\"");
    line("<DataItem Dimensions=\"3 3\" Format=\"XML\">" + std::to_string(row) + " 0 0  1 1 1  1 " +
         std::to_string(n) + " 3</DataItem>");
    dataset(path, {rows, n, 3});
    close("DataItem");
  }
  // Values written out in the XDMF itself.
  void inline_values(const std::string& attributes, const std::vector<double>& values, std::uint64_t columns) {
    std::string text;
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (i > 0) text += columns > 1 && i % columns == 0 ? '\n' : ' ';  // a row of points a line
      text += number(values[i]);
    }
    const std::uint64_t rows = values.size() / columns;
    const std::vector<std::uint64_t> shape = columns == 1 ? std::vector{rows} : std::vector{rows, columns};
    line("<DataItem" + attributes + " Dimensions=\"" + dimensions(shape) +
         "\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" + text + "</DataItem>");
  }
  void points(std::uint64_t n) {
    line("<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(n) +
         "\" NodesPerElement=\"1\"/>");
  }

 private:
  std::string h5_name_;
  std::ostringstream out_;
  int depth_ = 0;
};

// The grains' radius, the same for each, defined once and referred to from every time step: a
// paper-scale run has thousands of grains and tens of snapshots.
constexpr const char* kGrainRadius = "grain_radius";

void write_grains(XdmfText& xdmf, const RunFile& run) {
  const std::vector<std::uint64_t> shape = run.shape(snapshot(kPosition).value());
  const std::uint64_t rows = shape.at(0), n = shape.at(1);
  const std::vector<double> times = run.read(snapshot(kPosition).time()).values;
  const double radius = run.read(path_in(kGrains, kDiameter)).values.at(0) / 2;
  xdmf.inline_values(std::string(" Name=\"") + kGrainRadius + "\"", std::vector<double>(n, radius), 1);

  xdmf.open("Grid Name=\"grains\" GridType=\"Collection\" CollectionType=\"Temporal\"");
  for (std::uint64_t row = 0; row < rows; ++row) {
    xdmf.open("Grid Name=\"grains\" GridType=\"Uniform\"");
    xdmf.line("<Time Value=\"" + number(times.at(row)) + "\"/>");
    xdmf.points(n);
    xdmf.open("Geometry GeometryType=\"XYZ\"");
    xdmf.snapshot(snapshot(kPosition).value(), row, rows, n);
    xdmf.close("Geometry");
    for (const char* vector : {kVelocity, kAngularVelocity}) {
      xdmf.open(std::string("Attribute Name=\"") + vector + "\" AttributeType=\"Vector\" Center=\"Node\"");
      xdmf.snapshot(snapshot(vector).value(), row, rows, n);
      xdmf.close("Attribute");
    }
    xdmf.open("Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\"");
    // The reader wants the shape here too, before it follows the reference.
    xdmf.line("<DataItem Reference=\"XML\" Dimensions=\"" + std::to_string(n) +
              "\" Format=\"XML\">/Xdmf/Domain/DataItem[@Name=\"" + kGrainRadius + "\"]</DataItem>");
    xdmf.close("Attribute");
    xdmf.close("Grid");
  }
  xdmf.close("Grid");
}

// The texture's beads, fixed. Those of a startup's texture (particles/startup_beads) are left out: a
// static grid is drawn at every time step, and they were there only during the startup.
void write_beads(XdmfText& xdmf, const RunFile& run) {
  const std::string position = path_in(kBeads, kPosition);
  if (!run.exists(position)) return;
  const std::uint64_t n = run.shape(position).at(0);
  xdmf.open("Grid Name=\"beads\" GridType=\"Uniform\"");
  xdmf.points(n);
  xdmf.open("Geometry GeometryType=\"XYZ\"");
  xdmf.dataset(position, {n, 3});
  xdmf.close("Geometry");
  xdmf.open("Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\"");
  xdmf.inline_values("", std::vector<double>(n, run.read(path_in(kBeads, kDiameter)).values.at(0) / 2), 1);
  xdmf.close("Attribute");
  xdmf.close("Grid");
}

// The wall, a cylinder of the box's diameter D' and length L about the z axis, as a structured quad
// surface: two rings of points at z = 0 and z = L, the first point of each repeated at its end to close
// the seam. It is drawn here rather than stored in the run file: D' and L are all it takes.
void write_wall(XdmfText& xdmf, const RunFile& run) {
  const std::vector<double> edges = run.read(box_edges(kGrains)).values;  // [D', D', L]
  const double radius = edges.at(0) / 2, length = edges.at(2);
  std::vector<double> points;
  for (const double z : {0.0, length}) {
    for (int side = 0; side <= kWallSides; ++side) {
      const double angle = 2 * std::numbers::pi * (side % kWallSides) / kWallSides;
      points.insert(points.end(), {radius * std::cos(angle), radius * std::sin(angle), z});
    }
  }
  xdmf.open("Grid Name=\"wall\" GridType=\"Uniform\"");
  xdmf.line("<Topology TopologyType=\"2DSMesh\" Dimensions=\"" + dimensions({2, kWallSides + 1}) + "\"/>");
  xdmf.open("Geometry GeometryType=\"XYZ\"");
  xdmf.inline_values("", points, 3);
  xdmf.close("Geometry");
  xdmf.close("Grid");
}
}  // namespace

std::filesystem::path xdmf_path_for(const std::filesystem::path& run_file) {
  return std::filesystem::path(run_file).replace_extension(".xdmf2");
}

std::filesystem::path write_xdmf(const std::filesystem::path& run_file) {
  const std::filesystem::path path = xdmf_path_for(run_file);
  if (path == run_file) throw RunFileError(run_file.string() + ": its XDMF would replace it");
  const RunFile run(run_file);
  XdmfText xdmf(run_file.filename().string());
  xdmf.line("<?xml version=\"1.0\"?>");
  xdmf.line("<!-- pipeflow: the run file beside this one, for ParaView"
            " (README \"Opening a run in ParaView\") -->");
  xdmf.open("Xdmf Version=\"2.0\"");
  xdmf.open("Domain");
  write_grains(xdmf, run);
  write_beads(xdmf, run);
  write_wall(xdmf, run);
  xdmf.close("Domain");
  xdmf.close("Xdmf");

  write_file_whole(path, xdmf.str());
  return path;
}

std::optional<std::filesystem::path> write_xdmf_beside(const std::filesystem::path& run_file, std::ostream& notes) {
  try {
    return write_xdmf(run_file);
  } catch (const std::exception& e) {
    notes << "no XDMF for ParaView beside " << run_file.string() << ": " << e.what() << '\n';
    return std::nullopt;
  }
}

}  // namespace pipeflow::runfile
