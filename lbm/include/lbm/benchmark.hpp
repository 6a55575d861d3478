#pragma once
// `lbmix bench lbm`: lattice updates per second of a periodic box against the memory bandwidth
// measured in the same run with the same threads (the roofline of a bandwidth-bound update).
#include "lbm/config.hpp"

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::lbm {

enum class BenchPrecision { Double, Float, Both };

struct BenchmarkConfig {
  int size = 128;  // cubic box edge, cells
  int steps = 100; // timed steps (rounded up to even: one AA pair per two steps)
  BenchPrecision precision = BenchPrecision::Double;
  CollisionKind collision = CollisionKind::TRT;
  double tau = 0.6;
  int threads = 0;          // 0: OpenMP default
  bool thread_scan = false; // also measure 1 .. threads-1 threads (speed-up vs bandwidth ratio)
  bool with_force = false;  // include the Guo force field (24 or 12 B/cell more traffic)
  int prefetch_bytes = LatticeConfig{}.prefetch_bytes; // the lattice's software prefetch distance;
  // the same lattice without it is timed too, in the same run (prefetch_speedup_*)
  bool prefetch_scan = false; // also each candidate distance and the tuned one, stepped in turn
                              // (prefetch_scan_*; at the full thread count)
  std::size_t stream_bytes = std::size_t(1) << 30;
  std::ostream* log = nullptr; // progress lines
};

// The memory the benchmark's lattices hold at once (populations, velocity and force at the widest
// precision asked; with prefetch_scan one lattice per candidate distance and a tuned one), bytes.
double benchmark_memory_bytes(const BenchmarkConfig& cfg);

// Flat, unit-named figures in print order, e.g. mlups, stream_gb_s, bytes_per_lup,
// roofline_fraction. Throws std::invalid_argument for a bad configuration.
std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg);

} // namespace lbmix::lbm
