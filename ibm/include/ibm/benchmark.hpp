#pragma once
// `lbmix bench ibm`: throughput of the immersed-boundary substeps on a grid of the base-case
// spacing (Δ = 1, spheres of the base case's marker radius with markers 0.7Δ apart, randomly placed
// without overlap), in two forms: the global transfer over a whole marker set (a spread plan,
// interpolation and spreading on the grid: the coupled step's path for other bodies whose box is too
// large for a block) and the forcing on per-sphere dense blocks (the coupled step's path for spheres
// and other bodies: ibm/block_forcing.hpp).
#include "ibm/kernel.hpp"

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::ibm {

struct BenchmarkConfig {
  int n = 120;           // grid nodes per axis (periodic cube)
  int spheres = 300;     // number of spheres (placed at random without overlap)
  double radius = 5.549; // marker sphere radius in grid spacings (the input radius a_g of a = 6)
  double spacing = 0.7;  // marker spacing in grid spacings
  Kernel kernel = Kernel::Roma3;
  bool double_precision = false; // grid Real: float (false) or double (true)
  int repeats = 5;               // timed repetitions of each substep (the best one is reported)
  unsigned seed = 12345;         // placement of the spheres
  int base_case_spheres = 3600;  // for the base-case estimate
  int base_case_iterations = 3;  // forcing sweeps per step (the coupled step's default), block figures
                                 // and base-case estimate
  std::ostream* log = nullptr;   // progress lines, if given
};

// Figures, in order: threads, markers_per_sphere, markers_total; the global transfer (run here over
// the spheres' markers): pose_markers_per_s, plan_markers_per_s,
// interp_markers_per_s, spread_markers_per_s, forcing_iteration_markers_per_s (one sweep),
// loads_markers_per_s; the spheres' block forcing, in thread time per marker (one thread's cost)
// and per support cell: block_pose_ns_per_marker, block_stencil_ns_per_marker (the stencils: nodes
// and weights), block_interp_ns_per_marker (one interpolation), block_spread_ns_per_marker (one
// spreading with its force update), block_forcing_ns_per_marker (the whole forcing: stencils,
// base_case_iterations sweeps and the interpolation that measures the error left),
// block_gather_ns_per_node, block_scatter_ns_per_node, block_nodes_per_sphere (support cells),
// sphere_forcing_markers_per_s (markers over the wall time of a pass over all spheres on all
// threads, each as the coupled step forces it: pose into the thread's own marker set, gather,
// forcing, its load from those markers, scatter; and the barriers between groups of spheres whose
// supports share no node); then base_case_markers and base_case_ib_step_s (the spheres' part of one
// base-case IB step at that rate, the body loads included: no impeller, no u* sampling, no planning
// of the supports). Every time is the best of `repeats`; the interpolation and the spreading are
// differences of such bests (forcings cut after them), which a noisy machine can leave near zero
// or below: raise `repeats`. Throws std::invalid_argument naming the option out of range.
std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg);

} // namespace lbmix::ibm
