#include "coupling/io/units.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/flat_json.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

namespace lbmix::coupling {

namespace {

// Positive and finite, or InputError naming the parameter.
double positive(double v, std::string_view name) {
  if (!(std::isfinite(v) && v > 0))
    throw InputError(fmt::format("{} = {} must be positive and finite", name, v));
  return v;
}

} // namespace

double tau_from_nu(double nu_lattice, std::string_view quantity) {
  const double tau = 3.0 * nu_lattice + 0.5;
  if (!(std::isfinite(tau) && tau > 0.5))
    throw InputError(
        fmt::format("{}: relaxation time tau = 3*nu_lattice + 0.5 = {} (nu_lattice = {}) must be "
                    "> 0.5; the lattice viscosity must be positive",
                    quantity, tau, nu_lattice));
  return tau;
}

double nu_from_tau(double tau, std::string_view quantity) {
  if (!(std::isfinite(tau) && tau > 0.5))
    throw InputError(fmt::format("{} = {} must be > 0.5 (tau = 0.5 is zero viscosity)", quantity, tau));
  return (tau - 0.5) / 3.0;
}

std::string_view si_unit(Quantity q) {
  switch (q) {
  case Quantity::length:
    return "m";
  case Quantity::time:
    return "s";
  case Quantity::frequency:
    return "1/s";
  case Quantity::velocity:
    return "m/s";
  case Quantity::acceleration:
    return "m/s^2";
  case Quantity::density:
    return "kg/m^3";
  case Quantity::mass:
    return "kg";
  case Quantity::force:
    return "N";
  case Quantity::torque:
    return "N m";
  case Quantity::force_density:
    return "N/m^3";
  case Quantity::pressure:
    return "Pa";
  case Quantity::kinematic_viscosity:
    return "m^2/s";
  case Quantity::dynamic_viscosity:
    return "Pa s";
  case Quantity::energy:
    return "J";
  case Quantity::power:
    return "W";
  case Quantity::angle:
    return "rad";
  case Quantity::dimensionless:
    return "1";
  }
  return "?";
}

std::string_view lattice_unit(Quantity q) {
  switch (q) {
  case Quantity::length:
    return "lattice: dx";
  case Quantity::time:
    return "lattice: dt";
  case Quantity::frequency:
    return "lattice: 1/dt";
  case Quantity::velocity:
    return "lattice: dx/dt";
  case Quantity::acceleration:
    return "lattice: dx/dt^2";
  case Quantity::density:
    return "lattice: rho_f";
  case Quantity::mass:
    return "lattice: rho_f dx^3";
  case Quantity::force:
    return "lattice: rho_f dx^4/dt^2";
  case Quantity::torque:
    return "lattice: rho_f dx^5/dt^2";
  case Quantity::force_density:
    return "lattice: rho_f dx/dt^2";
  case Quantity::pressure:
    return "lattice: rho_f dx^2/dt^2";
  case Quantity::kinematic_viscosity:
    return "lattice: dx^2/dt";
  case Quantity::dynamic_viscosity:
    return "lattice: rho_f dx^2/dt";
  case Quantity::energy:
    return "lattice: rho_f dx^5/dt^2";
  case Quantity::power:
    return "lattice: rho_f dx^5/dt^3";
  case Quantity::angle:
    return "rad";
  case Quantity::dimensionless:
    return "1";
  }
  return "?";
}

void UnitsTable::add(std::string quantity, double si, std::string unit, double lattice) {
  rows_.push_back({std::move(quantity), si, std::move(unit), lattice});
}

void UnitsTable::add_dimensionless(std::string quantity, double value) {
  add(std::move(quantity), value, "", value);
}

void UnitsTable::print(std::ostream& os) const {
  std::size_t wq = 8, wu = 4;
  for (const auto& r : rows_) {
    wq = std::max(wq, r.quantity.size());
    wu = std::max(wu, r.si_unit.size());
  }
  os << fmt::format("{:<{}}  {:>14}  {:<{}}  {:>14}\n", "quantity", wq, "SI", "unit", wu, "lattice");
  os << fmt::format("{:-<{}}\n", "", wq + wu + 36);
  for (const auto& r : rows_)
    os << fmt::format("{:<{}}  {:>14.6g}  {:<{}}  {:>14.6g}\n", r.quantity, wq, r.si, r.si_unit, wu,
                      r.lattice);
}

Units::Units(double dx_m, double dt_s, double rho_kg_m3, double nu_m2_s, std::string_view nu_key)
    : dx_(positive(dx_m, "dx")), dt_(positive(dt_s, "dt")), rho_(positive(rho_kg_m3, "rho")),
      nu_(positive(nu_m2_s, nu_key)) {
  const double nu_lat = nu_ * dt_ / (dx_ * dx_);
  if (!(3.0 * nu_lat + 0.5 > 0.5) || !std::isfinite(nu_lat))
    throw InputError(fmt::format("{} = {} m^2/s with dx = {} m, dt = {} s gives tau = {} which must be > 0.5",
                                 nu_key, nu_, dx_, dt_, 3.0 * nu_lat + 0.5));
}

Units Units::from_lattice_viscosity(double length_m, double cells, double nu_m2_s, double nu_lattice,
                                    double rho_kg_m3) {
  const double dx = positive(length_m, "length") / positive(cells, "cells");
  tau_from_nu(nu_lattice, "nu_lattice");
  return Units(dx, nu_lattice * dx * dx / positive(nu_m2_s, "nu"), rho_kg_m3, nu_m2_s);
}

Units Units::from_tau(double length_m, double cells, double nu_m2_s, double tau, double rho_kg_m3) {
  return from_lattice_viscosity(length_m, cells, nu_m2_s, nu_from_tau(tau, "tau"), rho_kg_m3);
}

Units Units::from_time_step(double length_m, double cells, double nu_m2_s, double dt_s, double rho_kg_m3) {
  const double dx = positive(length_m, "length") / positive(cells, "cells");
  const double nu_lat = positive(nu_m2_s, "nu") * positive(dt_s, "dt") / (dx * dx);
  const double tau = 3.0 * nu_lat + 0.5;
  // With ν > 0 and Δt > 0 this can only fail through underflow, but the message must still
  // name the quantity (tau) and what it came from.
  if (!(tau > 0.5))
    throw InputError(fmt::format("tau = {} from nu = {} m^2/s, dt = {} s, dx = {} m must be > 0.5", tau,
                                 nu_m2_s, dt_s, dx));
  return Units(dx, dt_s, rho_kg_m3, nu_m2_s);
}

double Units::scale(Quantity q) const {
  const double dx = dx_, dt = dt_, rho = rho_;
  switch (q) {
  case Quantity::length:
    return dx;
  case Quantity::time:
    return dt;
  case Quantity::frequency:
    return 1.0 / dt;
  case Quantity::velocity:
    return dx / dt;
  case Quantity::acceleration:
    return dx / (dt * dt);
  case Quantity::density:
    return rho;
  case Quantity::mass:
    return rho * dx * dx * dx;
  case Quantity::force:
    return rho * dx * dx * dx * dx / (dt * dt);
  case Quantity::torque:
    return rho * dx * dx * dx * dx * dx / (dt * dt);
  case Quantity::force_density:
    return rho * dx / (dt * dt);
  case Quantity::pressure:
    return rho * dx * dx / (dt * dt);
  case Quantity::kinematic_viscosity:
    return dx * dx / dt;
  case Quantity::dynamic_viscosity:
    return rho * dx * dx / dt;
  case Quantity::energy:
    return rho * dx * dx * dx * dx * dx / (dt * dt);
  case Quantity::power:
    return rho * dx * dx * dx * dx * dx / (dt * dt * dt);
  case Quantity::angle:
  case Quantity::dimensionless:
    return 1.0;
  }
  return 1.0;
}

UnitsTable Units::table(const FlowScale& s) const {
  UnitsTable t;
  t.add("dx", dx_, "m", 1.0);
  t.add("dt", dt_, "s", 1.0);
  t.add("rho", rho_, "kg/m^3", 1.0);
  t.add("nu", nu_, "m^2/s", nu_lattice());
  t.add_dimensionless("tau", tau());
  if (s.length_m > 0)
    t.add(fmt::format("{0} (lattice: {0}/dx)", s.length_name), s.length_m, "m", length(s.length_m));
  if (s.velocity_m_s > 0) {
    t.add(s.velocity_name, s.velocity_m_s, "m/s", velocity(s.velocity_m_s));
    t.add_dimensionless("Ma = " + s.velocity_name + "/c_s", velocity(s.velocity_m_s) / lattice_sound_speed);
    if (s.length_m > 0)
      t.add_dimensionless(fmt::format("Re = {} {}/nu", s.velocity_name, s.length_name),
                          s.velocity_m_s * s.length_m / nu_);
  }
  return t;
}

void Units::to_json(FlatJson& json) const {
  json.set("dx_m", dx_);
  json.set("dt_s", dt_);
  json.set("rho_kg_m3", rho_);
  json.set("nu_m2_s", nu_);
  json.set("nu_lattice", nu_lattice());
  json.set("tau", tau());
}

TankLattice tank_lattice(const TankGroups& g) {
  positive(g.reynolds, "Re");
  positive(g.shields, "theta");
  positive(g.impeller_over_radius, "D/a");
  positive(g.height_over_width, "H/L");
  positive(g.impeller_over_width, "D/L");
  positive(g.radius_cells, "a");
  if (!(std::isfinite(g.density_ratio) && g.density_ratio > 1))
    throw InputError(fmt::format("rho_s/rho = {} must be > 1: theta = rho N^2 D^2/(g (rho_s - rho) 2a) needs "
                                 "heavier-than-liquid solids",
                                 g.density_ratio));
  if (!(std::isfinite(g.solids_fraction) && g.solids_fraction >= 0 && g.solids_fraction < 0.74))
    throw InputError(fmt::format("phi = {} must be in [0, 0.74)", g.solids_fraction));
  if (!(std::isfinite(g.impeller_volume_over_width3) && g.impeller_volume_over_width3 >= 0))
    throw InputError(fmt::format("Vi/L^3 = {} must be >= 0", g.impeller_volume_over_width3));

  TankLattice t;
  t.radius = g.radius_cells;
  t.impeller_diameter = g.impeller_over_radius * g.radius_cells;
  t.width = t.impeller_diameter / g.impeller_over_width;
  t.height = g.height_over_width * t.width;
  const double d2 = t.impeller_diameter * t.impeller_diameter;
  // Re = N D²/ν with N = 1/steps_per_revolution: one of ν and N follows from the other.
  if (!g.nu_lattice && !g.steps_per_revolution)
    throw InputError("tank groups: give nu_lattice or steps_per_revolution (or both)");
  if (g.steps_per_revolution)
    positive(*g.steps_per_revolution, "steps_per_revolution");
  if (g.nu_lattice) {
    t.tau = tau_from_nu(*g.nu_lattice, "nu_lattice");
    t.nu = *g.nu_lattice;
    t.steps_per_revolution = d2 / (g.reynolds * t.nu);
    if (g.steps_per_revolution &&
        std::abs(*g.steps_per_revolution - t.steps_per_revolution) > 1e-6 * t.steps_per_revolution)
      throw InputError(fmt::format(
          "steps_per_revolution = {} is inconsistent with Re = {}, nu_lattice = {}, D = {} "
          "(Re = N D^2/nu needs {})",
          *g.steps_per_revolution, g.reynolds, t.nu, t.impeller_diameter, t.steps_per_revolution));
  } else {
    t.steps_per_revolution = *g.steps_per_revolution;
    t.nu = d2 / (g.reynolds * t.steps_per_revolution);
    t.tau = tau_from_nu(t.nu, "nu_lattice (from Re, D and steps_per_revolution)");
  }
  t.revolutions_per_step = 1.0 / t.steps_per_revolution;
  t.angular_velocity = 2.0 * std::numbers::pi * t.revolutions_per_step;
  t.tip_speed = std::numbers::pi * t.revolutions_per_step * t.impeller_diameter;
  t.density_ratio = g.density_ratio;
  // θ = ρ N² D² / (g (ρs − ρ) 2a)  (Derksen 2012, "Flow System") solved for g.
  t.gravity = t.revolutions_per_step * t.revolutions_per_step * d2 /
              (g.shields * (g.density_ratio - 1.0) * 2.0 * t.radius);
  t.impeller_volume = g.impeller_volume_over_width3 * t.width * t.width * t.width;
  // φ = Vs/(L²H − Vi), Vs = M 4πa³/3.
  const double liquid_volume = t.width * t.width * t.height - t.impeller_volume;
  const double sphere_volume = 4.0 / 3.0 * std::numbers::pi * t.radius * t.radius * t.radius;
  t.n_spheres = std::llround(g.solids_fraction * liquid_volume / sphere_volume);
  t.solids_fraction = static_cast<double>(t.n_spheres) * sphere_volume / liquid_volume;
  return t;
}

Units tank_units(const TankLattice& tank, double particle_diameter_m, double gravity_m_s2, double rho_kg_m3) {
  const double dx = positive(particle_diameter_m, "particle diameter") / (2.0 * positive(tank.radius, "a"));
  // g_SI = g_lat Δx/Δt²
  const double dt = std::sqrt(positive(tank.gravity, "g_lattice") * dx / positive(gravity_m_s2, "g"));
  return Units(dx, dt, rho_kg_m3, tank.nu * dx * dx / dt);
}

UnitsTable tank_table(const TankGroups& g, const TankLattice& t, const Units& u) {
  UnitsTable table =
      u.table(FlowScale{"d", u.length_si(2.0 * t.radius), "u_tip", u.velocity_si(t.tip_speed)});
  table.add("L", u.length_si(t.width), "m", t.width);
  table.add("H", u.length_si(t.height), "m", t.height);
  table.add("D", u.length_si(t.impeller_diameter), "m", t.impeller_diameter);
  table.add("N", u.to_si(Quantity::frequency, t.revolutions_per_step), "rev/s", t.revolutions_per_step);
  table.add("g", u.acceleration_si(t.gravity), "m/s^2", t.gravity);
  table.add_dimensionless("steps per revolution", t.steps_per_revolution);
  table.add_dimensionless("Re = N D^2/nu", g.reynolds);
  table.add_dimensionless("theta (Shields)", g.shields);
  table.add_dimensionless("rho_s/rho", t.density_ratio);
  table.add_dimensionless("M (spheres)", static_cast<double>(t.n_spheres));
  table.add_dimensionless("phi (with M)", t.solids_fraction);
  return table;
}

} // namespace lbmix::coupling
