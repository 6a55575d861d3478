#pragma once
// The settling-sphere validation of ten Cate et al. (2002, Phys. Fluids 14:4012): a nylon sphere
// (d = 15 mm, rho_p = 1120 kg/m^3) released from rest 120 mm above the floor of a closed
// 100 x 100 x 160 mm box of silicon oil, cases E1-E4 (reference.hpp, validation.md section 1).
// The physical problem is converted to lattice units with the sphere diameter resolved by D cells
// and the time step chosen for a lattice velocity of u_inf (Mach number control); it then runs the
// coupled Suspension until the sphere rests on the floor.
#include "coupling/io/units.hpp"
#include "ibm/kernel.hpp"
#include "lbm/config.hpp"
#include "particles/near_contact.hpp"

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace lbmix::coupling {

struct SettlingConfig {
  std::string case_name = "E1";
  double diameter_cells = 16;         // D = d / dx (hydrodynamic diameter)
  double u_lattice = 0.03;            // lattice velocity of the case's u_inf: dt = u_lattice dx / u_inf
  double tau_max = 1.0;               // cap on tau (smaller dt where u_lattice would give a larger one)
  std::optional<double> input_radius; // a_g in cells; default: calibrated (below)
  // a - a_g in cells, instead of the calibration. Default (empty): a_g calibrated for the case's own
  // lattice viscosity (radius_calibration.hpp), since the offset depends on it (0.45 at nu = 0.003,
  // 0.34 at E2's nu = 0.117 for a = 8; E2's u_max error 2.4 % with the fixed 0.46, 0.6 % calibrated).
  std::optional<double> radius_offset;
  lbm::CollisionKind collision = lbm::CollisionKind::TRT;
  ibm::Kernel kernel = ibm::Kernel::Roma3;
  int forcing_iterations = 3;
  double restitution = 1.0;
  double friction = 0.1;
  // Near-contact model at the floor (suspension.hpp): the default of SuspensionConfig unless set.
  std::optional<particles::LubricationModel> lubrication_model;
  double end_time_s = 0; // 0: the case default
  int samples = 1000;    // about this many points of the time series
  std::ostream* log = nullptr;
};

struct SettlingResult {
  std::string case_name;
  std::vector<double> t_s, gap_m, u_m_s; // u > 0 downward
  double u_max_m_s = 0, t_u_max_s = 0;
  double u_max_experiment_m_s = 0, u_max_rel_error = 0;
  double reynolds = 0, stokes = 0; // the experiment's (Table 1)
  double reynolds_simulated = 0;   // rho_f u_max d / mu
  double dx_m = 0, dt_s = 0, tau = 0, nu_lattice = 0, input_radius = 0, radius = 0;
  std::array<int, 3> cells{};
  double min_gap_m = 0; // smallest gap reached (floor contact: >= 0)
  double final_gap_m = 0, final_u_m_s = 0;
  double max_rebound_m_s = 0; // largest upward velocity after the first approach to the floor
  long long steps = 0;
  double wall_s = 0, mlups = 0;
  double time_fluid_s = 0, time_ibm_s = 0, time_particles_s = 0;
};

SettlingResult run_settling(const SettlingConfig& cfg);

} // namespace lbmix::coupling
