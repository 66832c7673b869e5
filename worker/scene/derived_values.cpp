#include "scene/derived_values.h"

namespace pipeflow::scene {

namespace {
void add_contact(std::vector<DerivedValue>& values, const std::string& type, const dem::ContactParams& p) {
  const std::vector<DerivedValue> contact{
      {type, "r_eff", p.r_eff, "m"},          {type, "m_eff", p.m_eff, "kg"},
      {type, "rho_el", p.rho_el, "N m^-3/2"}, {type, "a_n", p.a_n, "s"},
      {type, "a_t", p.a_t, "Pa s"},           {type, "kt_coeff", p.kt_coeff, "N m^-3/2"},
      {type, "damp_n", p.damp_n, ""},         {type, "damp_t", p.damp_t, ""},
      {type, "friction", p.friction, ""},
  };
  values.insert(values.end(), contact.begin(), contact.end());
}

std::int64_t count(std::size_t n) { return static_cast<std::int64_t>(n); }
}  // namespace

std::vector<DerivedValue> derived_values(const dem::Derived& d) {
  std::vector<DerivedValue> values{
      {"", "particles", count(d.particles), ""},
      {"", "particle_radius", d.particle_radius, "m"},
      {"", "particle_mass", d.particle_mass, "kg"},
      {"", "particle_inertia", d.particle_inertia, "kg m^2"},
      {"", "restitution_beta", d.restitution_beta, "(m/s)^-1/5"},
      {"", "collision_time", d.collision_time, "s"},
      {"", "timestep", d.timestep, "s"},
      {"", "max_timestep", d.max_timestep, "s"},
      {"", "timestep_rule", d.timestep_rule, ""},
      {"", "wall_diameter", d.wall.diameter, "m"},
      {"", "bead_diameter", d.wall.bead_diameter, "m"},
      {"", "bead_count", count(d.wall.beads.size()), ""},
      {"", "texture_periodic", std::int64_t{d.wall.periodic}, ""},
      {"", "startup_wall_diameter", d.startup_wall.diameter, "m"},
      {"", "startup_bead_count", count(d.startup_wall.beads.size()), ""},
      {"", "total_steps", d.total_steps, ""},
      {"", "startup_steps", d.startup_steps, ""},
      {"", "slabs", std::int64_t{d.slabs}, ""},
      {"", "settle_time", d.settle_time, "s"},
      {"", "neighbor_cutoff", d.neighbor_cutoff, "m"},
  };
  add_contact(values, "particle_particle", d.particle_particle);
  add_contact(values, "particle_wall", d.particle_wall);
  if (d.particle_bead.rho_el > 0) add_contact(values, "particle_bead", d.particle_bead);
  return values;
}

}  // namespace pipeflow::scene
