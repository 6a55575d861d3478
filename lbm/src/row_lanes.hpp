#pragma once
// The cells of a row that do not fill whole vectors of cells, computed as one or two vectors.
//
// The step's row loops compute their cells in vectors, over whole lines of W cells (W = 64 bytes /
// sizeof(Real): one AVX-512 vector of cells; GCC picks the loop's own vector width). At odd time
// (the neighbour step) a row leaves cells over: its two x face cells, each a segment of its own
// link pattern, and the tail of its interior, (nx - 2) mod W cells. In the row loops they run in
// scalar code (the face cells one by one, each with its loop's set-up), several times the cost of a
// cell in a vector: a row of 152 cells in double has 144 cells in vectors and 8 in scalar code. At
// even time (the local step) a whole plane is one segment (its cells touch only their own index),
// its vectors from its first cell on a 64-byte boundary, which leaves the cells before it and a
// tail (a row of the fallback for lattices of few planes likewise). RowLanes collects them while the row's
// segments run (groups of consecutive cells sharing a link pattern) and computes them afterwards, packed into
// the lanes of whole vectors: per population a masked load for each group (its lanes only, the
// others at rest: w_i, no force) into a local block of W cells, the row loop's own collision code
// over the block, and a masked store per group. A cell computes the same bits in any lane of any
// vector (the row loops are translation invariant, tested), and each cell reads and writes only its
// own locations, so computing it after the rest of its row gives the values of computing it in the
// row: the same bits.
//
// Built only with AVX-512 (the masked loads and stores); elsewhere RowLanes packs nothing and the
// row loops keep their tails.
#include "lbm/d3q19.hpp"

#include <cassert>
#include <cstddef>
#include <cstdint>

#if defined(__AVX512F__)
#include <immintrin.h>
#define LBMIX_ROW_LANES 1
#else
#define LBMIX_ROW_LANES 0
#endif

namespace lbmix::lbm::detail {

using d3q19::Q;

#if LBMIX_ROW_LANES

// Masked loads and stores of W lanes: lanes outside the mask are not read (no fault either) or not
// written. `p` points at lane 0 (a lane outside the mask may lie outside the array).
template <class Real>
struct LaneMemory;

template <>
struct LaneMemory<double> {
  using Mask = __mmask8;
  typedef double V __attribute__((vector_size(64)));
  static V load(V keep, Mask m, const double* p) { return V(_mm512_mask_loadu_pd(__m512d(keep), m, p)); }
  static void store(double* p, Mask m, V x) { _mm512_mask_storeu_pd(p, m, __m512d(x)); }
  static V blend(V a, Mask m, V b) { return V(_mm512_mask_mov_pd(__m512d(a), m, __m512d(b))); }
};

template <>
struct LaneMemory<float> {
  using Mask = __mmask16;
  typedef float V __attribute__((vector_size(64)));
  static V load(V keep, Mask m, const float* p) { return V(_mm512_mask_loadu_ps(__m512(keep), m, p)); }
  static void store(float* p, Mask m, V x) { _mm512_mask_storeu_ps(p, m, __m512(x)); }
  static V blend(V a, Mask m, V b) { return V(_mm512_mask_mov_ps(__m512(a), m, __m512(b))); }
};

template <class Real>
struct RowLanes {
  static constexpr int width = 64 / int(sizeof(Real));
  // A row leaves at most three groups (at odd time two face cells and an interior tail, at even
  // time the cells before the first aligned one and a tail).
  static constexpr int capacity = 3;
  struct Group {
    const std::ptrdiff_t* so; // the link pattern of collide_segment: read f[so[i] + x] + sa[i],
    const Real* sa;           // write f[wo[i] + x] + wa[i]
    const std::ptrdiff_t* wo;
    const Real* wa;
    bool shift; // wall terms to add
    std::ptrdiff_t x;
    int count; // cells x .. x + count - 1, fewer than `width`
  };
  Group group[capacity]{};
  int n = 0;

  void add(const std::ptrdiff_t* so, const Real* sa, const std::ptrdiff_t* wo, const Real* wa, bool shift,
           std::ptrdiff_t x, int count) {
    assert(n < capacity && count > 0 && count < width);
    group[n++] = Group{so, sa, wo, wa, shift, x, count};
  }

  // The groups packed into vectors in their order (a group that does not fit the lanes left
  // starts the next vector), each vector collided once by `kernel`, the list emptied. The kernel
  // collides the W cells of a local block (the row loop's own code: kernel(g, fx, fy, fz, ux, uy,
  // uz) with population i of lane k at g[i W + k]); the block is filled and emptied with whole
  // vector stores and loads (a store of a few lanes followed by a load of all of them would wait
  // for the store to reach the cache).
  template <bool Force, bool StoreU, class Kernel>
  __attribute__((noinline)) void run(Real* f, const Real* fx, const Real* fy, const Real* fz, Real* ux,
                                     Real* uy, Real* uz, Kernel&& kernel) {
    int g0 = 0;
    while (g0 < n) {
      int g1 = g0, lanes = 0;
      while (g1 < n && lanes + group[g1].count <= width)
        lanes += group[g1++].count;
      bool plain = true; // no wall terms
      for (int k = g0; k < g1; ++k)
        plain = plain && !group[k].shift;
      const int count = g1 - g0;
      if (plain && count == 3)
        collide<3, false, Force, StoreU>(g0, count, f, fx, fy, fz, ux, uy, uz, kernel);
      else if (plain && count == 2)
        collide<2, false, Force, StoreU>(g0, count, f, fx, fy, fz, ux, uy, uz, kernel);
      else if (plain && count == 1)
        collide<1, false, Force, StoreU>(g0, count, f, fx, fy, fz, ux, uy, uz, kernel);
      else
        collide<0, true, Force, StoreU>(g0, count, f, fx, fy, fz, ux, uy, uz, kernel);
      g0 = g1;
    }
    n = 0;
  }

private:
  // Element e of array q relative to lane 0, as an address computed in integers (lane 0 may lie
  // outside the array, only the masked lanes are accessed: no out-of-bounds pointer arithmetic).
  template <class P>
  static P* at(P* q, std::ptrdiff_t e) {
    return reinterpret_cast<P*>(reinterpret_cast<std::uintptr_t>(q) + std::uintptr_t(e) * sizeof(Real));
  }

  // Groups g0 .. g0 + count - 1 (count = N where N > 0, known at compile time) collided as one
  // vector. Without wall terms (Terms false: a row's usual case, its two face cells and its tail at
  // odd time, a head and a tail at even time) the loops over populations and groups unroll, each
  // group's mask, lane 0 and links held in registers; the general form (N = 0, Terms: rows at a
  // moving wall) adds each group's wall terms. The loop with a run-time count reloaded each group's
  // fields for each of the 19 populations and tested its wall terms: its scalar work cost as much
  // as three whole vectors of cells. The same accesses and the same kernel: the same bits.
  template <int N, bool Terms, bool Force, bool StoreU, class Kernel>
  void collide(int g0, int count, Real* f, const Real* fx, const Real* fy, const Real* fz, Real* ux, Real* uy,
               Real* uz, Kernel& kernel) {
    using M = LaneMemory<Real>;
    using V = typename M::V;
    constexpr int K = N > 0 ? N : capacity;
    const int groups = N > 0 ? N : count;
    // Each group's fields in locals (the masked stores may alias the groups: fields read through
    // the group would be reloaded after each store).
    typename M::Mask mask[K]{};
    std::ptrdiff_t base[K]{}; // the index of lane 0 in the group's arrays: x - first lane
    const std::ptrdiff_t* so[K]{};
    const std::ptrdiff_t* wo[K]{};
    const Real* sa[K]{};
    const Real* wa[K]{};
    bool shift[K]{};
    int lane = 0;
#pragma GCC unroll 3
    for (int k = 0; k < groups; ++k) {
      const Group& G = group[g0 + k];
      mask[k] = typename M::Mask(((1u << G.count) - 1u) << lane);
      base[k] = G.x - lane;
      so[k] = G.so;
      wo[k] = G.wo;
      sa[k] = G.sa;
      wa[k] = G.wa;
      shift[k] = Terms && G.shift;
      lane += G.count;
    }
    alignas(64) Real g[Q * width];
    alignas(64) Real bf[3 * width];
    alignas(64) Real bu[3 * width];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) {
      V v = Real(d3q19::w[i]) - V{}; // lanes at rest
#pragma GCC unroll 3
      for (int k = 0; k < groups; ++k) {
        v = M::load(v, mask[k], at(f, so[k][i] + base[k]));
        if (shift[k])
          v = M::blend(v, mask[k], v + sa[k][i]);
      }
      __builtin_memcpy(g + i * width, &v, sizeof v);
    }
    if constexpr (Force) {
      const Real* src[3] = {fx, fy, fz};
      for (int a = 0; a < 3; ++a) {
        V v = V{};
#pragma GCC unroll 3
        for (int k = 0; k < groups; ++k)
          v = M::load(v, mask[k], at(src[a], base[k]));
        __builtin_memcpy(bf + a * width, &v, sizeof v);
      }
    }
    kernel(g, bf, bf + width, bf + 2 * width, bu, bu + width, bu + 2 * width);
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) {
      V v;
      __builtin_memcpy(&v, g + i * width, sizeof v);
#pragma GCC unroll 3
      for (int k = 0; k < groups; ++k)
        M::store(at(f, wo[k][i] + base[k]), mask[k], shift[k] ? v + wa[k][i] : v);
    }
    if constexpr (StoreU) {
      Real* dst[3] = {ux, uy, uz};
      for (int a = 0; a < 3; ++a) {
        V v;
        __builtin_memcpy(&v, bu + a * width, sizeof v);
#pragma GCC unroll 3
        for (int k = 0; k < groups; ++k)
          M::store(at(dst[a], base[k]), mask[k], v);
      }
    }
  }
};

#else

// Without AVX-512 nothing is packed: vectors of one cell, so that every segment is whole vectors
// and the row loops keep all their cells, tails included.
template <class Real>
struct RowLanes {
  static constexpr int width = 1;
  void add(const std::ptrdiff_t*, const Real*, const std::ptrdiff_t*, const Real*, bool, std::ptrdiff_t,
           int) {}
  template <bool Force, bool StoreU, class Kernel>
  void run(Real*, const Real*, const Real*, const Real*, Real*, Real*, Real*, Kernel&&) {}
};

#endif

} // namespace lbmix::lbm::detail
