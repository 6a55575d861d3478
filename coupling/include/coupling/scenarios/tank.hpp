#pragma once
// The stirred tank of Derksen (AIChE J 58:3266, 2012; ../shared/seeds): a square tank of side L and
// height H, no-slip all round (floor, side walls and the lid), a down-pumping pitched-blade turbine
// (ibm/pitched_blade_turbine.hpp) of diameter D at the centre of the cross section with its middle
// at z = H/2, rotating at Omega = -2 pi N e_z (clockwise seen from the top), and M spheres of one or
// two kinds that start as a random bed on the floor, the liquid at rest; the impeller is switched
// on at t = 0.
//
// Inputs are the paper's groups (Table 1) plus a resolution: Re = N D^2/nu, M, rho_s/rho, D/a0,
// theta = rho N^2 D^2/(g (rho_s - rho) 2 a0) (rho_s: the volume-averaged solids density), H/L, D/L,
// and a0 in lattice spacings, nu and steps per revolution (Re ties the last two; give one or both).
// phi = V_s/(L^2 H - V_i) follows from M. Each kind of sphere has a radius (over a0), a density
// ratio and a share of the solids mass.
//
// Lattice geometry: nodes 0 .. L-1 across, 0 .. H-1 up; the walls are the half-way planes at -1/2
// and L - 1/2 (H - 1/2), so the floor is z = -1/2, heights above the floor are z + 1/2, and the
// impeller centre is ((L-1)/2, (L-1)/2, (H-1)/2).
#include "coupling/io/flat_json.hpp"
#include "coupling/io/units.hpp"
#include "coupling/run/driver.hpp"
#include "coupling/scenarios/case_config.hpp"

#include "ibm/pitched_blade_turbine.hpp"

#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace lbmix::coupling {

struct TankKind {
  double radius_over_a0 = 1.0; // a_k / a0
  double density_ratio = 2.5;  // rho_s,k / rho
  double mass_share = 1.0;     // share of the solids mass (normalised over the kinds)
  double input_radius = 0.0;   // a_g in lattice spacings; 0: calibrated at the tank's viscosity
};

// The time windows and moments of the diagnostics, in revolutions (tN).
struct TankDiagnosticsConfig {
  double interval_revolutions = 0.05; // sampling of series, profiles and planes
  std::vector<std::array<double, 2>> profile_windows{{0, 2}, {4, 6}, {8, 10}, {18, 20}, {28, 30}, {48, 50}};
  std::array<double, 2> average_window{20, 50}; // Figs. 6, 7, 10, 11, 12 (the paper: tN = 20-50)
  std::vector<double> slip_times{21, 50};       // Fig. 4 (the paper: tN = 21 and 50)
  double near_bottom_over_a0 = 1.01;            // Fig. 11: z_p <= 1.01 a0 above the floor
  double still_speed_over_tip = 5e-3;           // Fig. 11: |u_p| <= 5e-3 v_tip is "still"
  double angle_resolved_degrees = 45;           // Fig. 12: impeller position (mod 90 degrees)
};

struct TankConfig {
  std::string preset = "base";
  // The groups (Table 1) and the resolution.
  double reynolds = 1920;
  long long spheres = 3600; // M
  double shields = 24;      // theta
  double impeller_over_radius = 24;
  double height_over_width = 5.0 / 6.0;
  double impeller_over_width = 0.4;
  double impeller_volume_over_width3 = 0.0018; // V_i/L^3 (impeller plus shaft; sizes hub and shaft)
  double radius = 6;                           // a0 [dx]
  std::optional<double> nu = 0.003;            // [dx^2/dt]
  std::optional<double> steps_per_revolution;  // 1/(N dt)
  std::vector<TankKind> kinds{TankKind{}};
  double revolutions = 50; // run length
  // The bed and the physical example (for the printed SI table only).
  std::uint64_t bed_seed = 1;
  double example_particle_diameter_m = 1e-3; // the paper's 1 mm glass beads
  double example_gravity_m_s2 = 9.8;
  double example_liquid_density_kg_m3 = 1000;
  TankDiagnosticsConfig diagnostics;
  // Method and output: the [fluid] [ibm] [particles] [run] tables of `lbmix run` (lattice size,
  // boundaries, gravity and spheres are the tank's own, not read).
  SuspensionConfig suspension;
  RunControl run;
  std::string source;        // the case file or preset name
  std::string resolved_toml; // every key with its effective value
};

// The tank in lattice units, derived from a TankConfig.
struct TankGeometry {
  int width = 0;                // L [dx] (nodes across)
  int height = 0;               // H [dx] (nodes up)
  double impeller_diameter = 0; // D [dx]
  double a0 = 0;                // [dx]
  double nu = 0, tau = 0;
  double steps_per_revolution = 0; // 1/N
  double revolutions_per_step = 0; // N
  double angular_velocity = 0;     // Omega = 2 pi N (the impeller turns about -z)
  double tip_speed = 0;            // pi N D
  double gravity = 0;              // g [dx/dt^2], from theta
  double mean_density_ratio = 0;   // volume-averaged rho_s/rho (theta's)
  std::array<double, 3> impeller_centre{0, 0, 0};
  ibm::PitchedBladeTurbine impeller;
  double impeller_volume = 0; // V_i [dx^3] of the geometry built
  std::vector<long long> spheres_per_kind;
  std::vector<double> radius_per_kind, density_per_kind;
  double solids_volume = 0, solids_fraction = 0; // V_s, phi = V_s/(L^2 H - V_i)
  double bed_height_estimate = 0;                // V_s/(L^2 * 0.6): the poured bed at random packing
  // Reference figures printed at start.
  double settling_reynolds = 0;      // Re_p_inf = U_inf 2 a0/nu (Schiller-Naumann drag)
  double zwietering_shields = 0;     // theta_js = s^2 Phi_m^0.26 Ar^-0.1 (2 a0/D)^-0.3, s = 6
  double archimedes = 0;             // Ar = g (rho_s - rho) (2 a0)^3/(rho nu^2)
  double zwietering_speed_ratio = 0; // N_js/N = sqrt(theta_js/theta)
};

// Derives the geometry; throws InputError naming the key and the accepted range (D >= L, theta <=
// 0, a tip speed above 0.2, tau <= 0.5, a bed reaching the impeller, more spheres than fit below
// it, ...).
TankGeometry tank_geometry(const TankConfig& c);
// The start-up table: the case, the lattice, the groups and the derived numbers, the physical example.
void print_tank_setup(std::ostream& os, const TankConfig& c, const TankGeometry& g);

// The presets: base, theta6, theta12, theta48, theta96, bidensity, bisize, demo.
std::vector<std::string> tank_presets();
// Reads a preset name or a case file (TOML, optionally `[tank] preset = "..."` to start from a
// preset) with "key=value" overrides; InputError for an unknown preset or key.
TankConfig read_tank(const std::string& preset_or_file, const std::vector<std::string>& overrides);

// The tank's state at t = 0: the fluid at rest, the bed (particles/bed_generator.hpp) with the
// input radii given or calibrated (cached), the impeller as a rotating body. Checks the memory
// first. Used by run_tank and by `lbmix bench coupled --tank`.
struct TankState {
  SystemState state;
  std::size_t impeller_markers = 0;
};
TankState make_tank_state(const TankConfig& c, const TankGeometry& g, std::ostream* log);

struct TankRunOptions {
  std::filesystem::path output;
  bool overwrite = false;
  bool resume = false;
  std::ostream* log = nullptr;
  std::filesystem::path json;
};

struct TankRunResult {
  FlatJson summary;
  RunResult run;
};

TankRunResult run_tank(const TankConfig& c, const TankRunOptions& o);

} // namespace lbmix::coupling
