#pragma once
// `lbmix bench ibm`: throughput of the immersed-boundary substeps on a grid of the base-case
// spacing (Δ = 1, spheres of radius 6 with markers 0.7Δ apart, randomly placed without overlap).
#include "ibm/kernel.hpp"

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::ibm {

struct BenchmarkConfig {
  int n = 120;          // grid nodes per axis (periodic cube)
  int spheres = 300;    // number of spheres (placed at random without overlap)
  double radius = 6.0;  // sphere radius in grid spacings
  double spacing = 0.7; // marker spacing in grid spacings
  Kernel kernel = Kernel::Roma3;
  bool double_precision = false; // grid Real: float (false) or double (true)
  int repeats = 5;               // timed repetitions of each substep (the best one is reported)
  unsigned seed = 12345;         // placement of the spheres
  int base_case_spheres = 3600;  // for the base-case estimate
  int base_case_iterations = 2;  // forcing sweeps per step in the base-case estimate
  std::ostream* log = nullptr;   // progress lines, if given
};

// Figures, in order: threads, markers_per_sphere, markers_total, pose_markers_per_s,
// plan_markers_per_s, interp_markers_per_s, spread_markers_per_s, forcing_iteration_markers_per_s,
// loads_markers_per_s, base_case_markers, base_case_ib_step_s (estimate of one IB step of the base case:
// pose + plan + base_case_iterations sweeps + final error interpolation + loads, at the measured rates).
std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg);

} // namespace lbmix::ibm
