#include "run_summary.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace pipeflow::worker {

namespace {
// JSON members in the order given (a summary reads top-down); values are JSON texts already.
using Members = std::vector<std::pair<std::string, std::string>>;

std::string quoted(std::string_view s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      q += '\\';
      q += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", c);
      q += escape;
    } else {
      q += c;
    }
  }
  return q + '"';
}

// The shortest text that reads back as the same double; null for NaN and Inf, which JSON lacks.
std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, x).ptr);
}

std::string json_list(const std::vector<std::string>& strings) {
  std::string list = "[";
  for (const std::string& s : strings) list += (list.size() > 1 ? ", " : "") + quoted(s);
  return list + "]";
}

std::string json_object(const Members& members, int indent) {
  const std::string inner(indent + 2, ' ');
  std::string object = "{";
  for (std::size_t i = 0; i < members.size(); ++i)
    object += (i ? ",\n" : "\n") + inner + quoted(members[i].first) + ": " + members[i].second;
  return object + "\n" + std::string(indent, ' ') + "}";
}

std::string json_value(const scene::DerivedValue& d) {
  if (const double* x = std::get_if<double>(&d.value)) return json_number(*x);
  if (const std::int64_t* n = std::get_if<std::int64_t>(&d.value)) return std::to_string(*n);
  return quoted(std::get<std::string>(d.value));
}

std::string format(const char* fmt, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, x);
  return buffer;
}

std::string join(const std::vector<std::string>& strings) {
  std::string joined;
  for (const std::string& s : strings) joined += (joined.empty() ? "" : " ") + s;
  return joined;
}
}  // namespace

std::string to_json(const RunSummary& s) {
  // The derived values: top-level ones, then one object per contact type, in the list's order.
  Members derived;
  std::vector<std::pair<std::string, Members>> contact_types;
  for (const scene::DerivedValue& d : s.derived) {
    if (d.group.empty()) {
      derived.emplace_back(d.name, json_value(d));
      continue;
    }
    if (contact_types.empty() || contact_types.back().first != d.group)
      contact_types.emplace_back(d.group, Members{});
    contact_types.back().second.emplace_back(d.name, json_value(d));
  }
  for (const auto& [type, members] : contact_types) derived.emplace_back(type, json_object(members, 4));

  auto statistic = [&s](double x) { return s.samples > 0 ? json_number(x) : "null"; };
  Members summary{
      {"particles", std::to_string(s.particles)},
      {"steps", std::to_string(s.steps)},
      {"simulated_time", json_number(s.simulated_time)},
      {"wall_time", json_number(s.wall_time)},
      {"particle_steps_per_second", json_number(s.particle_steps_per_second)},
      {"samples", std::to_string(s.samples)},
      {"settle_time", json_number(s.settle_time)},
      {"mean_axial_velocity", statistic(s.mean_axial_velocity)},
      {"mass_flux", statistic(s.mass_flux)},
      {"mass_flux_z0", statistic(s.mass_flux_z0)},
      {"mass_flux_z0_sigma", statistic(s.mass_flux_z0_sigma)},
      {"jammed", s.jammed ? "true" : "false"},
      {"jam_time", s.jam_time ? json_number(*s.jam_time) : "null"},
      {"stopped_early", s.stopped_early ? "true" : "false"},
      {"effects", json_list(s.effects)},
      {"startup_effects", json_list(s.startup_effects)},
      {"timestep", json_number(s.timestep)},
      {"timestep_rule", quoted(s.timestep_rule)},
      {"neighbor_rebuilds", std::to_string(s.neighbor_rebuilds)},
      {"output", quoted(s.output)},
      {"saved_state", s.saved_state.empty() ? "null" : quoted(s.saved_state)},
      {"derived", json_object(derived, 2)},
  };
  return json_object(summary, 0) + "\n";
}

std::string to_text(const RunSummary& s) {
  std::ostringstream out;
  auto row = [&out](const char* name, const std::string& value) {
    out << "  " << name << std::string(28 - std::string(name).size(), ' ') << value << '\n';
  };
  out << "pipeflow run summary\n";
  row("particles", std::to_string(s.particles));
  row("steps", std::to_string(s.steps));
  row("simulated time", format("%.6g s", s.simulated_time));
  row("wall time", format("%.3f s", s.wall_time));
  row("particle-steps per second", format("%.4g", s.particle_steps_per_second));
  row("timestep", format("%.4g s", s.timestep) + " (" + s.timestep_rule + ")");
  if (s.samples > 0) {
    row("statistics", std::to_string(s.samples) + " samples from t = " + format("%.4g s", s.settle_time));
    row("mean axial velocity", format("%.5g m/s (downward positive)", s.mean_axial_velocity));
    row("mass flux Q = N m <v_z>/L", format("%.5g kg/s", s.mass_flux));
    row("mass flux at z = 0",
        format("%.5g kg/s", s.mass_flux_z0) + format(", sigma %.4g kg/s", s.mass_flux_z0_sigma));
  } else {
    row("statistics", "none: the run ended before the settle time, t = " + format("%.4g s", s.settle_time));
  }
  row("jammed", s.jam_time
                    ? format("yes, from t = %.4g s", *s.jam_time) + (s.stopped_early ? " (run stopped)" : "")
                    : "no");
  row("effects", join(s.effects));
  if (!s.startup_effects.empty()) row("effects during startup", join(s.startup_effects));
  row("neighbour list rebuilds", std::to_string(s.neighbor_rebuilds));
  out << "  derived:\n";
  for (const scene::DerivedValue& d : s.derived) {
    std::string value;
    if (const double* x = std::get_if<double>(&d.value))
      value = format("%.6g", *x);
    else if (const std::int64_t* n = std::get_if<std::int64_t>(&d.value))
      value = std::to_string(*n);
    else
      value = std::get<std::string>(d.value);
    out << "    " << (d.group.empty() ? "" : d.group + ".") << d.name << " = " << value
        << (d.unit.empty() ? "" : " " + d.unit) << '\n';
  }
  row("output", s.output);
  if (!s.saved_state.empty()) row("saved state", s.saved_state);
  return out.str();
}

}  // namespace pipeflow::worker
