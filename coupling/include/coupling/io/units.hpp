#pragma once
// One unit converter for every physical <-> lattice conversion (style.md item 4, after OpenLB's
// UnitConverter). Inside the solver Δ = Δt = 1 and ρ = 1 (design.md "Numbers to respect"); a
// `Units` value holds the SI size of those three units (Δx [m], Δt [s], ρ_ref [kg/m³]) plus the
// fluid's kinematic viscosity, which fixes the relaxation time τ = 3ν_lat + 1/2 (c_s² = 1/3).
//
// Two ways in:
//  - physical inputs (a length in m resolved by N cells, ν in m²/s, and one of ν_lat, τ or Δt):
//    the ten Cate settling cases and `lbmix run`;
//  - the paper's dimensionless groups (Derksen 2012, Table 1: Re, θ, D/a, ρs/ρ, H/L, D/L, φ) plus
//    a resolution (a in Δ, ν_lat, steps per revolution): `tank_lattice`, then `tank_units` once a
//    physical particle size and g are chosen.
// Every run starts by printing `Units::table(...)` (SI and lattice side by side).
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

class FlatJson;

// Lattice speed of sound of D3Q19, c_s = 1/√3 (lattice units).
inline constexpr double lattice_sound_speed = 0.57735026918962576451;

// τ = 3ν_lat + 1/2, the BGK (and TRT shear-mode) relaxation time for Δ = Δt = 1.
// Throws InputError naming `quantity` (and the values) if τ ≤ 0.5 or ν_lat is not finite:
// τ ≤ 0.5 is a zero or negative viscosity, which LB cannot run.
double tau_from_nu(double nu_lattice, std::string_view quantity = "nu");
// ν_lat = (τ − 1/2)/3; throws InputError naming `quantity` if τ ≤ 0.5.
double nu_from_tau(double tau, std::string_view quantity = "tau");

// The physical dimensions a lattice value can have. `Units::scale(q)` is the SI value of one
// lattice unit of q, built from Δx, Δt and ρ_ref by dimensional analysis.
enum class Quantity {
  length,              // m              Δx
  time,                // s              Δt
  frequency,           // 1/s (rad/s)    1/Δt: rotation rates, revolutions per time
  velocity,            // m/s            Δx/Δt
  acceleration,        // m/s²           Δx/Δt²
  density,             // kg/m³          ρ
  mass,                // kg             ρΔx³
  force,               // N              ρΔx⁴/Δt²
  torque,              // N m            ρΔx⁵/Δt²
  force_density,       // N/m³           ρΔx/Δt²   (the LB body force per cell)
  pressure,            // Pa             ρΔx²/Δt²  (also stress)
  kinematic_viscosity, // m²/s           Δx²/Δt
  dynamic_viscosity,   // Pa s           ρΔx²/Δt
  energy,              // J              ρΔx⁵/Δt²
  power,               // W              ρΔx⁵/Δt³
  angle,               // rad            1 (the same in both)
  dimensionless,       // 1              1
};
// SI unit symbol of a quantity, e.g. "m/s".
std::string_view si_unit(Quantity q);
// The lattice unit of a quantity as written in output files' `units` attributes, e.g.
// "lattice: dx/dt" (dx, dt the lattice spacing and time step, rho_f the fluid density), and "1"
// for a dimensionless quantity.
std::string_view lattice_unit(Quantity q);

// One row of the start-up table: the quantity, its SI value and unit, and its lattice value.
// Dimensionless rows have si == lattice and an empty unit.
struct UnitsTableRow {
  std::string quantity;
  double si = 0;
  std::string si_unit;
  double lattice = 0;
};

class UnitsTable {
public:
  void add(std::string quantity, double si, std::string si_unit, double lattice);
  void add_dimensionless(std::string quantity, double value);
  const std::vector<UnitsTableRow>& rows() const { return rows_; }
  // Aligned table: quantity | SI value | unit | lattice value.
  void print(std::ostream& os) const;

private:
  std::vector<UnitsTableRow> rows_;
};

// The flow scales that make Re and Ma: a characteristic length (e.g. the sphere diameter d) and
// velocity (e.g. u∞, or the impeller tip speed).
struct FlowScale {
  std::string length_name = "d";
  double length_m = 0;
  std::string velocity_name = "U";
  double velocity_m_s = 0;
};

class Units {
public:
  // Δx [m], Δt [s], ρ_ref [kg/m³] and the fluid's ν [m²/s]. Throws InputError if any is not
  // positive and finite, or if the resulting τ ≤ 0.5; `nu_key` names ν in that message.
  Units(double dx_m, double dt_s, double rho_kg_m3, double nu_m2_s, std::string_view nu_key = "nu");

  // Δx = length_m/cells, and Δt chosen so that ν [m²/s] becomes ν_lat: Δt = ν_lat Δx²/ν.
  static Units from_lattice_viscosity(double length_m, double cells, double nu_m2_s, double nu_lattice,
                                      double rho_kg_m3);
  // As above with ν_lat = (τ − 1/2)/3; τ ≤ 0.5 throws InputError naming "tau".
  static Units from_tau(double length_m, double cells, double nu_m2_s, double tau, double rho_kg_m3);
  // Δx = length_m/cells and a given Δt [s]; τ follows and must exceed 0.5 (InputError naming
  // "tau" with Δt and ν in the message otherwise).
  static Units from_time_step(double length_m, double cells, double nu_m2_s, double dt_s, double rho_kg_m3);

  double dx() const { return dx_; }
  double dt() const { return dt_; }
  double rho() const { return rho_; }
  double nu_si() const { return nu_; }
  double nu_lattice() const { return to_lattice(Quantity::kinematic_viscosity, nu_); }
  double tau() const { return 3.0 * nu_lattice() + 0.5; }

  // SI value of one lattice unit of q.
  double scale(Quantity q) const;
  double to_lattice(Quantity q, double si) const { return si / scale(q); }
  double to_si(Quantity q, double lattice) const { return lattice * scale(q); }

  // Shorthands for the common ones (SI -> lattice and back).
  double length(double m) const { return to_lattice(Quantity::length, m); }
  double length_si(double cells) const { return to_si(Quantity::length, cells); }
  double time(double s) const { return to_lattice(Quantity::time, s); }
  double time_si(double steps) const { return to_si(Quantity::time, steps); }
  double velocity(double m_s) const { return to_lattice(Quantity::velocity, m_s); }
  double velocity_si(double lat) const { return to_si(Quantity::velocity, lat); }
  double acceleration(double m_s2) const { return to_lattice(Quantity::acceleration, m_s2); }
  double acceleration_si(double lat) const { return to_si(Quantity::acceleration, lat); }
  double force(double n) const { return to_lattice(Quantity::force, n); }
  double force_si(double lat) const { return to_si(Quantity::force, lat); }
  double density(double kg_m3) const { return to_lattice(Quantity::density, kg_m3); }
  double density_si(double lat) const { return to_si(Quantity::density, lat); }

  // Δx, Δt, ρ, ν, τ, the scale length in cells (e.g. d/Δx), the scale velocity, Re = U L/ν and
  // Ma = U_lat/c_s. Callers append their own rows (θ, steps per revolution, ...).
  UnitsTable table(const FlowScale& scale) const;
  void print_table(std::ostream& os, const FlowScale& scale) const { table(scale).print(os); }
  // Writes dx_m, dt_s, rho_kg_m3, nu_m2_s, nu_lattice, tau into `json`.
  void to_json(FlatJson& json) const;

private:
  double dx_, dt_, rho_, nu_;
};

// The base case of Derksen (2012), Table 1, in dimensionless groups plus a lattice resolution.
// Defaults are the paper's: Re = 1920, θ = 24, D/a = 24, ρs/ρ = 2.5, H/L = 5/6, D/L = 0.4,
// φ = 0.083, V_impeller = 0.0018 L³, a = 6Δ, ν = 0.003, 3600 steps per revolution.
// Re = N D²/ν, a = 6 and D/a = 24 fix N ν; of ν_lat and steps per revolution give one and the
// other follows, or give both and they must agree with Re (relative 1e-6).
struct TankGroups {
  double reynolds = 1920;                       // Re = N D²/ν
  double shields = 24;                          // θ = ρ N² D² / (g (ρs − ρ) 2a)
  double impeller_over_radius = 24;             // D/a
  double density_ratio = 2.5;                   // ρs/ρ
  double height_over_width = 5.0 / 6.0;         // H/L
  double impeller_over_width = 0.4;             // D/L
  double solids_fraction = 0.083;               // φ = Vs/(L²H − Vi)
  double impeller_volume_over_width3 = 0.0018;  // Vi/L³ (impeller plus shaft)
  double radius_cells = 6;                      // a/Δ (hydrodynamic radius)
  std::optional<double> nu_lattice = 0.003;     // ν in Δ²/Δt
  std::optional<double> steps_per_revolution{}; // 1/(N Δt)
};

// The tank in lattice units, derived from TankGroups.
struct TankLattice {
  double width = 0;                // L [Δ]
  double height = 0;               // H [Δ]
  double impeller_diameter = 0;    // D [Δ]
  double radius = 0;               // a [Δ]
  double nu = 0;                   // ν [Δ²/Δt]
  double tau = 0;                  // 3ν + 1/2
  double steps_per_revolution = 0; // 1/N
  double revolutions_per_step = 0; // N [1/Δt]
  double angular_velocity = 0;     // Ω = 2πN [rad/Δt]
  double tip_speed = 0;            // πND [Δ/Δt]
  double gravity = 0;              // g [Δ/Δt²] from θ
  double density_ratio = 0;        // ρs/ρ
  double impeller_volume = 0;      // Vi [Δ³]
  long long n_spheres = 0;         // M = round(φ (L²H − Vi) / (4πa³/3))
  double solids_fraction = 0;      // φ with the rounded M
};

// Derives the lattice tank; throws InputError naming the group on a non-positive or
// inconsistent input (and on τ ≤ 0.5).
TankLattice tank_lattice(const TankGroups& groups);
// SI units for a tank given a physical particle diameter 2a [m], gravity [m/s²] and liquid
// density [kg/m³]: Δx = 2a/(2a_lat), Δt from g_SI = g_lat Δx/Δt². The paper's example: d = 1 mm,
// g = 9.8 gives D = 12 mm, N = 49.5 rev/s and ν = 3.71e-6 m²/s.
Units tank_units(const TankLattice& tank, double particle_diameter_m, double gravity_m_s2, double rho_kg_m3);
// The start-up table of a tank: Units::table with d and the tip speed, plus Re, θ, N, M, ...
UnitsTable tank_table(const TankGroups& groups, const TankLattice& tank, const Units& units);

} // namespace lbmix::coupling
