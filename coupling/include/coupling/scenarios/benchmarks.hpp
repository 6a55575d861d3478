#pragma once
// The benchmarks behind `lbmix bench`: the libraries' own (fluid kernel against the memory
// bandwidth, IB transfer rates, hard-sphere events), reached through libcoupling so that apps/
// depends on coupling alone (design.md dependency rule), and the coupled step itself.
#include "ibm/benchmark.hpp"
#include "lbm/benchmark.hpp"
#include "particles/benchmark.hpp"
#include "particles/placement.hpp" // particles::PlacementError: the gas found no room

#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::coupling {

// `lbmix bench coupled`: the coupled step of a `lbmix run` case (default: the dense periodic box of
// the speed issue, validation/cases/dense_periodic_box.toml: 96^3 cells, 81 spheres of a = 6,
// phi = 8.3 %, nu = 0.003) or a tank (a preset or a tank case file: the bed, the impeller), no
// output, `warmup` steps and then `steps` timed ones, per stage; then as many plain fluid steps of
// the same lattice (the fluid alone, in the same run).
struct CoupledBenchmarkConfig {
  std::string case_file; // empty: the built-in dense box
  std::string tank;      // a tank preset or case file instead of a `lbmix run` case
  std::vector<std::string> overrides;
  int warmup = 10;
  int steps = 40;
  int threads = 0;          // 0: the OpenMP default
  bool thread_scan = false; // also 1 thread: the speed-up from 1 to `threads`
  std::ostream* log = nullptr;
};

// Figures: cells, spheres, markers, threads, step_wall_s (per timed step), time_<stage>_s and
// time_fluid_s / time_ibm_s / time_particles_s (stage groups) and time_fluid_only_s (the plain fluid
// steps) over the timed steps, ibm_particles_over_fluid ((step - fluid only)/fluid only: all the
// coupling adds, the u* sampling inside the fluid stage included), step_over_fluid_only, mlups; with
// thread_scan the same at 1 thread (suffix _t1; its blocks of steps interleaved with those at
// `threads` on the same state, so that the machine's spells fall on both), speedup_step (1-thread
// step time over the multi-thread one) and, measured in the same run, the machine's own speed-ups
// from 1 to `threads`:
// speedup_compute_reference (arithmetic alone, lbm::measure_compute_seconds) and
// speedup_stream_reference (the in-place stream of 19 arrays, lbm::measure_update19).
std::vector<std::pair<std::string, double>> run_coupled_benchmark(const CoupledBenchmarkConfig& cfg);

} // namespace lbmix::coupling
