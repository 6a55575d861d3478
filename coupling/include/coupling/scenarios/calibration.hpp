#pragma once
// Hydrodynamic-radius calibration (Ladd 1994, JFM 271:285; the paper, "Numerical procedure"): a
// fixed sphere of input radius a_g in a fully periodic cube of N cells, creeping flow driven by a
// body force f. At steady state the drag is F = f N^3 (the whole cell is forced, the interior
// fluid too), the superficial velocity U = (1/N^3) sum rho u. The hydrodynamic radius a is the
// radius for which F = 6 pi mu a U K(2a/N), K the simple-cubic-array drag of Sangani & Acrivos
// (1982). The calibration solves for the a_g that gives a = A.
#include "ibm/kernel.hpp"
#include "lbm/config.hpp"

#include <ostream>
#include <vector>

namespace lbmix::coupling {

struct DragRunConfig {
  int box = 24;            // N
  double input_radius = 6; // a_g
  double nu = 0.003;       // lattice viscosity
  lbm::CollisionKind collision = lbm::CollisionKind::TRT;
  ibm::Kernel kernel = ibm::Kernel::Roma3;
  double marker_spacing = 0.7;
  int forcing_iterations = 3;
  double particle_reynolds = 0.05; // target Re_p = U 2a/nu of the creeping flow
  double tolerance = 1e-5;         // relative change of the extrapolated U between samples
  long long max_steps = 2000000;
  std::ostream* log = nullptr;
};

struct DragRunResult {
  double drag = 0;    // F = f N^3 (lattice units)
  double drag_ib = 0; // the measured IB force on the sphere (equal at steady state)
  double superficial_velocity = 0;
  double hydrodynamic_radius = 0;
  double no_slip_error_max = 0;
  long long steps = 0;
  double wall_s = 0;
};

// Runs one fixed-sphere drag simulation to steady state (Aitken extrapolation of U over samples
// a fraction of the viscous time apart) and solves for the hydrodynamic radius.
DragRunResult run_drag(const DragRunConfig& cfg);

// K measured for a sphere of radius a: F / (6 pi mu a U).
double drag_coefficient(const DragRunResult& r, double a, double nu);

// Solves K_SA(2a/N) 6 pi nu a U = F for a in (0, N/2).
double hydrodynamic_radius(double drag, double superficial_velocity, double nu, int box);

struct CalibrationConfig {
  double target_radius = 6;       // A
  DragRunConfig run;              // box, nu, ... (input_radius is the starting guess; 0: A - 0.5)
  double radius_tolerance = 1e-3; // |a - A| to stop
  int max_iterations = 8;
  std::vector<int> check_boxes; // other box sizes for the drag check with the final a_g
};

struct CalibrationResult {
  double input_radius = 0;
  double hydrodynamic_radius = 0;
  int iterations = 0;
  std::vector<int> check_boxes;
  std::vector<double> check_k, check_k_sa, check_rel_error;
  double sa_drag_rel_error_max = 0;
  double wall_s = 0;
};

CalibrationResult calibrate(const CalibrationConfig& cfg);

// The smallest box calibrate() accepts for a target radius A (2A < box - 4, and run_drag's 8
// cells), and a box of about
// `edge_over_radius` A raised to at least ceil(2A) + 5 and to run_drag's 8 cells: the defaults of
// `lbmix calibrate` (4 A, drag checks at 3 A and 5 A) and of the calibration inside run and tank (4 A).
int smallest_calibration_box(double target_radius);
int calibration_box(double target_radius, double edge_over_radius);

} // namespace lbmix::coupling
