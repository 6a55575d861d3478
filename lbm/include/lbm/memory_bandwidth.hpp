#pragma once
// A STREAM-like measurement of the memory bandwidth with the current OpenMP threads
// (McCalpin's copy and triad kernels, a non-temporal copy, an in-place update of one array and one of
// 19 arrays together), used as the roofline of
// the lattice update; and a compute-bound probe, the reference of a thread scan's speed-up where the
// work is the core's arithmetic.
#include <cstddef>

namespace lbmix::lbm {

struct BandwidthResult {
  double copy_gb_s;        // c = a, counting read + write-allocate + write (24 B per element)
  double triad_gb_s;       // a = b + s c, counting 2 reads + write-allocate + write (32 B)
  double copy_nt_gb_s;     // c = a with non-temporal stores (16 B), 0 where unavailable
  double update_gb_s;      // a = s a in place: read and write back the same lines (16 B), as the
                           // lattice step moves its populations
  double update19_gb_s;    // 19 arrays updated in place together, 8 cells at a time (16 B an
                           // element): the lines of the lattice's local step, 19 read and 19 write
                           // streams a thread
  double best_gb_s;        // the highest of the five
  std::size_t bytes_total; // size of the three arrays together (the 19 arrays take as much, not at once)
};

// Runs each kernel `repeats` times, over three arrays of `bytes_total`/3 bytes (about 1 GB by
// default, far beyond any cache) or, for the 19-array update, over 19 of `bytes_total`/19, and keeps
// the best time of each; every rate 0 where `bytes_total` is too small for the arrays.
BandwidthResult measure_bandwidth(std::size_t bytes_total = std::size_t(1) << 30, int repeats = 6);

// The 19-array in-place update alone (BandwidthResult::update19_gb_s), over 19 arrays of
// `bytes_total`/19 bytes, the best of `repeats`; 0 where `bytes_total` is too small for 8 elements
// of each array.
double measure_update19(std::size_t bytes_total = std::size_t(1) << 30, int repeats = 6);

// Seconds in which each of the current OpenMP threads runs the same `iterations` rounds of 48
// independent multiply-adds held in registers (no memory traffic), the best of `repeats`. The time
// at 1 thread over that at T threads, times T, is the speed-up the machine gives arithmetic alone:
// the cores of a shared virtual machine need not all run at full speed at once. `team`, if given,
// receives the number of threads that ran.
double measure_compute_seconds(long iterations = 20'000'000, int repeats = 3, int* team = nullptr);

} // namespace lbmix::lbm
