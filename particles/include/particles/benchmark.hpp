#pragma once
// `lbmix bench particles`: a granular gas in a walled cube, e = 1, mu = 0 (so kinetic energy must
// be conserved to round-off), spheres of radius 1 placed at random without overlap at the given
// packing fraction with Gaussian velocities (zero spin). Each size runs `steps` steps of the
// event-driven motion with dt such that the rms speed covers `displacement_per_step_over_radius`
// radii per step (the coupled base case moves far less, a/U ~ 960 steps, so this is a harder,
// collision-rich regime). Timing covers advance_with_collisions only.
#include <cstdint>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::particles {

struct BenchmarkConfig {
  std::vector<int> spheres{1000, 3600, 10000}; // `--spheres N` replaces this by {N}
  double packing_fraction = 0.3;
  double displacement_per_step_over_radius = 0.05;
  int steps = 200;
  std::uint64_t seed = 7;
  std::ostream* log = nullptr; // progress lines, if given
};

// Figures, in order, for each size N: step_wall_s_n<N> (mean wall time per step),
// collisions_per_s_n<N>, collisions_n<N>, energy_rel_drift_n<N> (|E_end - E_0|/E_0),
// max_overlap_over_radius_n<N> (largest overlap at any step end, over the radius); then over all
// sizes: collisions_per_s (total collisions / total time), energy_rel_drift (largest),
// max_overlap_over_radius (largest) and, with two or more sizes, step_cost_exponent (least-squares
// slope of log step time against log N: 1 for linear cost).
std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg);

} // namespace lbmix::particles
