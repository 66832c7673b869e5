#include "summary/run_summary.h"

#include <cstdio>

namespace pipeflow::summary {

namespace {
std::string format(const char* fmt, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, x);
  return buffer;
}

std::string join(const google::protobuf::RepeatedPtrField<std::string>& strings) {
  std::string joined;
  for (const std::string& s : strings) joined += (joined.empty() ? "" : " ") + s;
  return joined;
}

std::string value_text(const v1::DerivedValue& d) {
  switch (d.value_case()) {
    case v1::DerivedValue::kNumber:
      return format("%.6g", d.number());
    case v1::DerivedValue::kCount:
      return std::to_string(d.count());
    case v1::DerivedValue::kText:
      return d.text();
    case v1::DerivedValue::VALUE_NOT_SET:
      break;
  }
  return "";
}
}  // namespace

std::string text_row(std::string_view name, std::string_view value) {
  constexpr std::size_t kNameColumn = 28;
  std::string row = "  ";
  row += name;
  row.append(kNameColumn > name.size() ? kNameColumn - name.size() : 1, ' ');
  row += value;
  return row + '\n';
}

std::string to_text(const v1::RunSummary& s) {
  std::string out;
  auto row = [&out](std::string_view name, const std::string& value) { out += text_row(name, value); };
  row("particles", std::to_string(s.particles()));
  row("steps", std::to_string(s.steps()));
  row("simulated time", format("%.6g s", s.simulated_time()));
  row("wall time", format("%.3f s", s.wall_time()));
  if (s.wall_time() > 0)
    row("outside the core's steps", format("%.3f s", s.wall_time_outside_core()) +
                                        format(" (%.2f %% of it: sampling, output, service, checkpoints)",
                                               100 * s.wall_time_outside_core() / s.wall_time()));
  row("particle-steps per second", format("%.4g", s.particle_steps_per_second()));
  row("threads", std::to_string(s.threads()));
  row("timestep", format("%.4g s", s.timestep()) + " (" + s.timestep_rule() + ")");
  if (s.samples() > 0) {
    row("statistics", std::to_string(s.samples()) + " samples from t = " + format("%.4g s", s.settle_time()));
    row("mean axial velocity", format("%.5g m/s (downward positive)", s.mean_axial_velocity()));
    row("mass flux Q = N m <v_z>/L", format("%.5g kg/s", s.mass_flux()));
    row("mass flux at z = 0",
        format("%.5g kg/s", s.mass_flux_z0()) + format(", sigma %.4g kg/s", s.mass_flux_z0_sigma()));
  } else {
    row("statistics", "none: the run ended before the settle time, t = " + format("%.4g s", s.settle_time()));
  }
  row("jammed", s.has_jam_time()
                    ? format("yes, from t = %.4g s", s.jam_time()) + (s.stopped_early() ? " (run stopped)" : "")
                    : "no");
  row("effects", join(s.effects()));
  if (!s.startup_effects().empty()) row("effects during startup", join(s.startup_effects()));
  row("neighbour list rebuilds", std::to_string(s.neighbor_rebuilds()));
  if (!s.derived().empty()) out += "  derived:\n";  // summaries stored before they had any have none
  for (const v1::DerivedValue& d : s.derived())
    out += "    " + (d.group().empty() ? "" : d.group() + ".") + d.name() + " = " + value_text(d) +
           (d.unit().empty() ? "" : " " + d.unit()) + '\n';
  return out;
}

}  // namespace pipeflow::summary
