#include "lbm/memory_bandwidth.hpp"

#include "lbm/aligned_buffer.hpp"
#include "lbm/lattice.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <omp.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace lbmix::lbm {

namespace {
template <class Fn>
double best_seconds(int repeats, Fn&& fn) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}
} // namespace

// The lattice's lines moved alone: 19 arrays updated in place together (f_q = s f_q, q = 0..18, at
// one cell index, 8 cells at a time), as the local step of the AA pattern reads and writes back the
// populations of its cells: 19 read and 19 write streams a thread, which a machine may serve faster
// than one stream (the Intel kind: 61-63 GB/s against 42-46). The arrays are padded as the
// lattice's are (Lattice::population_stride), over `bytes_total` in all. Returns the best of
// `repeats`, in GB/s (16 B an element).
double measure_update19(std::size_t bytes_total, int repeats) {
  constexpr int q_count = d3q19::Q; // the lattice's direction arrays
  const std::ptrdiff_t m = std::ptrdiff_t(bytes_total / (q_count * sizeof(double))) / 8 * 8;
  if (m == 0)
    return 0.0; // too small for one chunk of each array
  const auto stride = std::ptrdiff_t(Lattice<double>::population_stride(std::size_t(m)));
  AlignedBuffer<double> f{std::size_t(stride * q_count)};
  double* pf = f.data();
  // First touch by the threads that update the same cells (static schedule in both loops).
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t c = 0; c < m; c += 8)
    for (int q = 0; q < q_count; ++q)
      for (int k = 0; k < 8; ++k)
        pf[q * stride + c + k] = 1.0 + 0.01 * q;
  const double t = best_seconds(repeats, [&] {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t c = 0; c < m; c += 8)
      for (int q = 0; q < q_count; ++q) {
        double* p = pf + q * stride + c;
#pragma omp simd aligned(p : 64)
        for (int k = 0; k < 8; ++k)
          p[k] = 0.999 * p[k];
      }
  });
  return 2.0 * double(m) * q_count * sizeof(double) / t * 1e-9;
}

BandwidthResult measure_bandwidth(std::size_t bytes_total, int repeats) {
  BandwidthResult r{};
  // First, in a function of its own: its arrays are freed before the three below are allocated.
  r.update19_gb_s = measure_update19(bytes_total, repeats);
  const std::ptrdiff_t n = std::ptrdiff_t(bytes_total / (3 * sizeof(double))) / 8 * 8;
  if (n == 0)
    return r; // too small for the three arrays: every rate 0
  AlignedBuffer<double> a{std::size_t(n)}, b{std::size_t(n)}, c{std::size_t(n)};
  double* pa = a.data();
  double* pb = b.data();
  double* pc = c.data();
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    pa[i] = 1.0;
    pb[i] = 2.0;
    pc[i] = 0.0;
  }
  const double scalar = 3.0;
  const double t_copy = best_seconds(repeats, [&] {
#pragma omp parallel for simd schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      pc[i] = pa[i];
  });
  const double t_triad = best_seconds(repeats, [&] {
#pragma omp parallel for simd schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      pa[i] = pb[i] + scalar * pc[i];
  });
  double t_nt = 0.0;
#if defined(__SSE2__)
  t_nt = best_seconds(repeats, [&] {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; i += 8)
      for (int k = 0; k < 8; k += 2)
        _mm_stream_pd(pc + i + k, _mm_load_pd(pb + i + k));
    _mm_sfence();
  });
#endif
  const double t_update = best_seconds(repeats, [&] {
#pragma omp parallel for simd schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i)
      pb[i] = 0.999 * pb[i];
  });
  const double bytes = double(n) * sizeof(double);
  r.copy_gb_s = 3.0 * bytes / t_copy * 1e-9;
  r.triad_gb_s = 4.0 * bytes / t_triad * 1e-9;
  r.copy_nt_gb_s = t_nt > 0.0 ? 2.0 * bytes / t_nt * 1e-9 : 0.0;
  r.update_gb_s = 2.0 * bytes / t_update * 1e-9;
  r.best_gb_s = std::max({r.copy_gb_s, r.triad_gb_s, r.copy_nt_gb_s, r.update_gb_s, r.update19_gb_s});
  r.bytes_total = std::size_t(3 * bytes);
  return r;
}

double measure_compute_seconds(long iterations, int repeats, int* team) {
  double sink = 0.0;
  int size = 0;
  const double t = best_seconds(repeats, [&] {
    double all = 0.0;
#pragma omp parallel reduction(+ : all)
    {
#pragma omp single nowait
      size = omp_get_num_threads();
      // 48 chains: 12 vectors of 4 doubles with AVX2, more than the multiply-add units' latency
      // times their throughput on Zen 3, so the units, not the chains, set the pace (6 vectors of 8
      // with AVX-512 may leave a core with two 512-bit units short of 8 chains: a reference of its
      // own build, the same code at 1 and N threads); m < 1 keeps them finite.
      double acc[48];
      for (int k = 0; k < 48; ++k)
        acc[k] = 1.0 + 1e-3 * k + 1e-6 * omp_get_thread_num();
      const double m = 0.999999999, a = 1e-9;
      for (long i = 0; i < iterations; ++i) {
#pragma omp simd
        for (int k = 0; k < 48; ++k)
          acc[k] = acc[k] * m + a;
      }
      for (int k = 0; k < 48; ++k)
        all += acc[k];
    }
    sink += all;
  });
  volatile double keep = sink; // the sums are used: the loop is not left out
  (void)keep;
  if (team)
    *team = size;
  return t;
}

} // namespace lbmix::lbm
