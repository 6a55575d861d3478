#pragma once
// A STREAM-like measurement of the memory bandwidth with the current OpenMP threads
// (McCalpin's copy and triad kernels, a non-temporal copy and an in-place update), used as the roofline of
// the lattice update.
#include <cstddef>

namespace lbmix::lbm {

struct BandwidthResult {
  double copy_gb_s;        // c = a, counting read + write-allocate + write (24 B per element)
  double triad_gb_s;       // a = b + s c, counting 2 reads + write-allocate + write (32 B)
  double copy_nt_gb_s;     // c = a with non-temporal stores (16 B), 0 where unavailable
  double update_gb_s;      // a = s a in place: read and write back the same lines (16 B), as the
                           // lattice step moves its populations
  double best_gb_s;        // the highest of the four
  std::size_t bytes_total; // size of the three arrays together
};

// Runs each kernel `repeats` times over three arrays of `bytes_total`/3 bytes (about 1 GB by
// default, far beyond any cache) and keeps the best time of each.
BandwidthResult measure_bandwidth(std::size_t bytes_total = std::size_t(1) << 30, int repeats = 6);

} // namespace lbmix::lbm
