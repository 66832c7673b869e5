#include "scene/derived_values.h"

namespace pipeflow::scene {

namespace {
// group: "" or the contact type ("particle_particle", "particle_wall", "particle_bead"); unit: SI in
// H5MD's syntax, symbols each with its power ("kg m+2"; runfile/h5md_format.h), "" when dimensionless
// or a count.
v1::DerivedValue named(const std::string& group, const std::string& name, const std::string& unit) {
  v1::DerivedValue v;
  v.set_group(group);
  v.set_name(name);
  v.set_unit(unit);
  return v;
}
v1::DerivedValue value(const std::string& group, const std::string& name, double x, const std::string& unit) {
  v1::DerivedValue v = named(group, name, unit);
  v.set_number(x);
  return v;
}
v1::DerivedValue value(const std::string& group, const std::string& name, std::int64_t n, const std::string& unit) {
  v1::DerivedValue v = named(group, name, unit);
  v.set_count(n);
  return v;
}
v1::DerivedValue value(const std::string& group, const std::string& name, const std::string& text,
                       const std::string& unit) {
  v1::DerivedValue v = named(group, name, unit);
  v.set_text(text);
  return v;
}

void add_contact(std::vector<v1::DerivedValue>& values, const std::string& type, const dem::ContactParams& p) {
  const std::vector<v1::DerivedValue> contact{
      value(type, "r_eff", p.r_eff, "m"),          value(type, "m_eff", p.m_eff, "kg"),
      value(type, "rho_el", p.rho_el, "N m-3/2"), value(type, "a_n", p.a_n, "s"),
      value(type, "a_t", p.a_t, "Pa s"),           value(type, "kt_coeff", p.kt_coeff, "N m-3/2"),
      value(type, "damp_n", p.damp_n, ""),         value(type, "damp_t", p.damp_t, ""),
      value(type, "friction", p.friction, ""),
  };
  values.insert(values.end(), contact.begin(), contact.end());
}

std::int64_t count(std::size_t n) { return static_cast<std::int64_t>(n); }
}  // namespace

std::vector<v1::DerivedValue> derived_values(const dem::Derived& d) {
  std::vector<v1::DerivedValue> values{
      value("", "particles", count(d.particles), ""),
      value("", "particle_radius", d.particle_radius, "m"),
      value("", "particle_mass", d.particle_mass, "kg"),
      value("", "particle_inertia", d.particle_inertia, "kg m+2"),
      value("", "restitution_beta", d.restitution_beta, "m-1/5 s+1/5"),
      value("", "collision_time", d.collision_time, "s"),
      value("", "timestep", d.timestep, "s"),
      value("", "max_timestep", d.max_timestep, "s"),
      value("", "timestep_rule", d.timestep_rule, ""),
      value("", "wall_diameter", d.wall.diameter, "m"),
      value("", "bead_diameter", d.wall.bead_diameter, "m"),
      value("", "bead_count", count(d.wall.beads.size()), ""),
      value("", "texture_periodic", std::int64_t{d.wall.periodic}, ""),
      value("", "startup_wall_diameter", d.startup_wall.diameter, "m"),
      value("", "startup_bead_count", count(d.startup_wall.beads.size()), ""),
      value("", "total_steps", d.total_steps, ""),
      value("", "startup_steps", d.startup_steps, ""),
      value("", "slabs", std::int64_t{d.slabs}, ""),
      value("", "settle_time", d.settle_time, "s"),
      value("", "neighbor_cutoff", d.neighbor_cutoff, "m"),
  };
  add_contact(values, "particle_particle", d.particle_particle);
  add_contact(values, "particle_wall", d.particle_wall);
  if (d.particle_bead.rho_el > 0) add_contact(values, "particle_bead", d.particle_bead);
  return values;
}

}  // namespace pipeflow::scene
