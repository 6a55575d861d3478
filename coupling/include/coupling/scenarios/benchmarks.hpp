#pragma once
// The benchmarks behind `lbmix bench`: the libraries' own (fluid kernel against the memory
// bandwidth, IB transfer rates, hard-sphere events), reached through libcoupling so that apps/
// depends on coupling alone (design.md dependency rule), and the coupled step itself.
#include "ibm/benchmark.hpp"
#include "lbm/benchmark.hpp"
#include "particles/benchmark.hpp"

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::coupling {

// `lbmix bench coupled`: the coupled step of a `lbmix run` case (default: the dense periodic box of
// the speed issue, validation/cases/dense_periodic_box.toml: 96^3 cells, 81 spheres of a = 6,
// phi = 8.3 %, nu = 0.003), no output, `warmup` steps and then `steps` timed ones, per stage.
struct CoupledBenchmarkConfig {
  std::string case_file; // empty: the built-in dense box
  std::vector<std::string> overrides;
  int warmup = 10;
  int steps = 40;
  int threads = 0;          // 0: the OpenMP default
  bool thread_scan = false; // also 1 thread: the speed-up from 1 to `threads`
  std::ostream* log = nullptr;
};

// Figures: cells, spheres, markers, threads, step_wall_s (per timed step), time_<stage>_s and
// time_fluid_s / time_ibm_s / time_particles_s over the timed steps, ibm_particles_over_fluid
// ((ibm + particles)/fluid), mlups; with thread_scan the same at 1 thread (suffix _t1) and
// speedup_step (1-thread step time over the multi-thread one).
std::vector<std::pair<std::string, double>> run_coupled_benchmark(const CoupledBenchmarkConfig& cfg);

} // namespace lbmix::coupling
