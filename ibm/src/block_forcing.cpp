#include "ibm/block_forcing.hpp"

#include "transfer_impl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define LBMIX_BLOCK_AVX 1
#else
#define LBMIX_BLOCK_AVX 0
#endif

namespace lbmix::ibm {

namespace {

inline int wrap(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}

// Per marker and axis, the block-local node of each of the W stencil entries and its weight.
// The first node and the weights of the unbounded lattice are computed for all markers in one
// vector loop (KernelTraits::weights, the values axis_stencil starts from, with the same
// operations in each lane); axis_stencil itself is taken only where a wall drops a node, the one
// case in which it changes them (a periodic axis only wraps the nodes, done below).
// From them, per marker, the W^2 (z, y) row weights w_z w_y with their row starts, and the W x
// weights on W consecutive nodes from the row start (`rows`; s.w3, s.i3). A wall on x cuts a
// stencil: its nodes beyond the wall carry weight 0 and were clamped into the block, so the row
// start is moved to keep the nodes with weight inside W consecutive ones. Without `rows` (a block
// that wraps a periodic x axis whole, or is narrower than W) the W^3 weights and nodes. The markers
// whose stencils need no wall, wrap or clamp on any axis (the common case) get their rows at once,
// the values of the general construction, in a first loop over all markers; the general
// construction then runs over the others only (s.general).
template <Kernel K>
void block_stencils(const std::array<int, 3>& grid_n, const std::array<bool, 3>& periodic, double inv_h,
                    const GridBlock& b, const MarkerSet& m, std::size_t first, std::size_t last, bool rows,
                    BlockForcingScratch& s) {
  constexpr int W = KernelTraits<K>::width;
  constexpr int W2 = W * W;
  constexpr int W3 = W2 * W;
  const std::size_t count = last - first;
  const std::size_t nx = std::size_t(b.n[0]), nxy = nx * std::size_t(b.n[1]);
  s.w.resize(count * 3 * W);
  s.w3.resize(count * (rows ? W2 + W : W3));
  s.i3.resize(count * (rows ? W2 : W3));
  if constexpr (KernelTraits<K>::vector_weights) {
    s.lo.resize(count * 3);
    s.wv.resize(count * 3 * W);
    for (int a = 0; a < 3; ++a) {
      const double* x = m.position[a].data() + first;
      int* lo = s.lo.data() + std::size_t(a) * count;
      double* wv = s.wv.data() + std::size_t(a) * W * count; // weight k of marker l at k count + l
      // Vectorised by the compiler (an `omp simd` would keep wl in memory, one copy per lane); the
      // floor as a truncation corrected downwards, as std::floor for |v| < 2^31, and the square root
      // without errno and speculated in every lane (-fno-math-errno and -fno-trapping-math for this
      // file, ibm/CMakeLists.txt).
      for (std::size_t l = 0; l < count; ++l) {
        const double sl = x[l] * inv_h;
        const double v = sl - KernelTraits<K>::half_width;
        int fl = static_cast<int>(v);
        fl -= double(fl) > v ? 1 : 0;
        const int lo_l = fl + 1;
        double wl[W];
        KernelTraits<K>::weights(sl, lo_l, wl);
        lo[l] = lo_l;
#pragma GCC unroll 4
        for (int k = 0; k < W; ++k)
          wv[std::size_t(k) * count + l] = wl[k];
      }
    }
  }
  // The plain markers (no wall, wrap or clamp on any axis) in one loop over local copies of the
  // bounds and scratch pointers (the stores below could otherwise alias them: reloaded per
  // marker); `general` lists the others (all markers without the row fast path), for the
  // construction below.
  s.general.clear();
  s.general.reserve(count); // no allocation once grown
  if (!(KernelTraits<K>::vector_weights && rows)) {
    for (std::size_t l = 0; l < count; ++l)
      s.general.push_back(std::uint32_t(l));
  } else {
    int lo_min[3], lo_max[3], blo[3];
    for (int a = 0; a < 3; ++a) {
      blo[a] = b.lo[a];
      // plain along a: lo - b.lo in [0, b.n - W], and on a wall axis lo in [0, grid_n - W]; never
      // on a periodic axis the block spans whole
      const bool full = periodic[a] && b.n[a] == grid_n[a];
      lo_min[a] = periodic[a] ? b.lo[a] : std::max(0, b.lo[a]);
      lo_max[a] = periodic[a] ? b.lo[a] + b.n[a] - W : std::min(grid_n[a], b.lo[a] + b.n[a]) - W;
      if (full)
        lo_max[a] = lo_min[a] - 1;
    }
    const int* __restrict lx = s.lo.data();
    const int* __restrict ly = lx + count;
    const int* __restrict lz = ly + count;
    const double* __restrict wv = s.wv.data();
    double* __restrict w3 = s.w3.data();
    std::uint32_t* __restrict i3 = s.i3.data();
    const std::uint32_t unx = std::uint32_t(nx), unxy = std::uint32_t(nxy);
    for (std::size_t l = 0; l < count; ++l) {
      const int lo[3] = {lx[l], ly[l], lz[l]};
      if (lo[0] < lo_min[0] || lo[0] > lo_max[0] || lo[1] < lo_min[1] || lo[1] > lo_max[1] ||
          lo[2] < lo_min[2] || lo[2] > lo_max[2]) {
        s.general.push_back(std::uint32_t(l));
        continue;
      }
      double wa[3 * W];
      for (int a = 0; a < 3; ++a)
        for (int k = 0; k < W; ++k)
          wa[a * W + k] = wv[(std::size_t(a) * W + std::size_t(k)) * count + l];
      double* rw = w3 + l * (W2 + W);
      std::uint32_t* ri = i3 + l * W2;
      for (int kx = 0; kx < W; ++kx)
        rw[W2 + kx] = wa[kx];
      const std::uint32_t i0 = std::uint32_t(lo[2] - blo[2]) * unxy + std::uint32_t(lo[1] - blo[1]) * unx +
                               std::uint32_t(lo[0] - blo[0]);
      for (int kz = 0; kz < W; ++kz)
        for (int ky = 0; ky < W; ++ky) {
          rw[kz * W + ky] = wa[2 * W + kz] * wa[W + ky];
          ri[kz * W + ky] = i0 + std::uint32_t(kz) * unxy + std::uint32_t(ky) * unx;
        }
    }
  }
  for (const std::uint32_t marker : s.general) {
    const std::size_t l = marker;
    int ix[3 * W]; // per axis, the block-local nodes
    for (int a = 0; a < 3; ++a) {
      double* wa = &s.w[(l * 3 + std::size_t(a)) * W];
      int lo = 0;
      bool done = false; // the vector loop's values are axis_stencil's here
      if constexpr (KernelTraits<K>::vector_weights) {
        lo = s.lo[std::size_t(a) * count + l];
        done = periodic[a] || (lo >= 0 && lo + W <= grid_n[a]);
        for (int k = 0; k < W; ++k)
          wa[k] = s.wv[(std::size_t(a) * W + std::size_t(k)) * count + l];
      }
      // On a wall axis axis_stencil's own nodes: they are lo + k but where it moved them (a marker
      // whose stencil lies wholly beyond the wall forces the wall's node with weight 1).
      int wall_node[W];
      const bool own_nodes = !done && !periodic[a];
      if (!done) {
        const AxisStencil st = axis_stencil<K>(m.position[a][first + l] * inv_h, grid_n[a], periodic[a]);
        lo = st.lo;
        for (int k = 0; k < W; ++k) {
          wa[k] = st.w[k];
          wall_node[k] = st.node[k];
        }
      }
      const bool full = periodic[a] && b.n[a] == grid_n[a];
      for (int k = 0; k < W; ++k) {
        int li = (own_nodes ? wall_node[k] : lo + k) - b.lo[a];
        if (full)
          li = wrap(lo + k, grid_n[a]) - b.lo[a];
        else if (li < 0 || li >= b.n[a]) {
          if (wa[k] != 0.0)
            throw std::invalid_argument("block_direct_forcing: a marker's stencil leaves its block");
          li = std::clamp(li, 0, b.n[a] - 1); // a dropped node beyond a wall: weight 0
        }
        ix[a * W + k] = li;
      }
    }
    // The rows (or the W^3 nodes) from the per-axis nodes and weights.
    const double* w = &s.w[l * 3 * W];
    if (rows) {
      double* wl = &s.w3[l * (W2 + W)];
      std::uint32_t* il = &s.i3[l * W2];
      bool consecutive = true;
      int lowest = ix[0]; // the lowest x node with a weight
      bool any = false;
      for (int k = 0; k < W; ++k) {
        consecutive = consecutive && ix[k] == ix[0] + k;
        if (w[k] != 0.0 && (!any || ix[k] < lowest)) {
          lowest = ix[k];
          any = true;
        }
      }
      const int x0 = consecutive ? ix[0] : std::clamp(lowest, 0, b.n[0] - W);
      for (int kx = 0; kx < W; ++kx)
        wl[W2 + kx] = 0.0;
      for (int k = 0; k < W; ++k) {
        const int j = ix[k] - x0; // outside [0, W) only for a clamped node of weight 0
        if (j >= 0 && j < W)
          wl[W2 + j] += w[k];
      }
      for (int kz = 0; kz < W; ++kz)
        for (int ky = 0; ky < W; ++ky) {
          wl[kz * W + ky] = w[2 * W + kz] * w[W + ky];
          il[kz * W + ky] = std::uint32_t(std::size_t(ix[2 * W + kz]) * nxy + std::size_t(ix[W + ky]) * nx +
                                          std::size_t(x0));
        }
    } else {
      double* wl = &s.w3[l * W3];
      std::uint32_t* il = &s.i3[l * W3];
      int k = 0;
      for (int kz = 0; kz < W; ++kz)
        for (int ky = 0; ky < W; ++ky) {
          const double wyz = w[2 * W + kz] * w[W + ky];
          const std::size_t oy = std::size_t(ix[2 * W + kz]) * nxy + std::size_t(ix[W + ky]) * nx;
          for (int kx = 0; kx < W; ++kx, ++k) {
            wl[k] = wyz * w[kx];
            il[k] = std::uint32_t(oy + std::size_t(ix[kx]));
          }
        }
    }
  }
}

template <Kernel K>
BlockForcingResult forcing_k(const std::array<int, 3>& grid_n, const std::array<bool, 3>& periodic,
                             double spacing, GridBlock& b, MarkerSet& m, std::size_t first, std::size_t last,
                             const ForcingConfig& cfg, BlockForcingScratch& s) {
  constexpr int W = KernelTraits<K>::width;
  constexpr int W3 = W * W * W;
  const double inv_h = 1.0 / spacing;
  const double area_to_volume = inv_h * inv_h; // dV_l/h^3 = A_l/h^2
  const double inv_response = 1.0 / cfg.response;
  const std::size_t count = last - first;
  // The rows of the stencils (block_stencils), unless the block wraps a periodic x axis whole or is
  // narrower than W.
  const bool rows = !(periodic[0] && b.n[0] == grid_n[0]) && b.n[0] >= W;
  constexpr int W2 = W * W;
  block_stencils<K>(grid_n, periodic, inv_h, b, m, first, last, rows, s);
  s.gv.resize(4 * count); // no allocation once grown
  // The block's velocity, interleaved (x, y, z, 0 per node): a node's three components in one
  // 4-wide vector.
  double* u4 = b.u.data();
  for (std::size_t l = first; l < last; ++l)
    for (int d = 0; d < 3; ++d)
      m.force[d][l] = 0.0;

  // fn(node, weight) over the stencil of marker l (block-local).
  auto for_stencil = [&](std::size_t l, auto&& fn) {
    if (rows) {
      const double* wl = &s.w3[l * (W2 + W)];
      const std::uint32_t* il = &s.i3[l * W2];
      for (int r = 0; r < W2; ++r)
        for (int kx = 0; kx < W; ++kx)
          fn(il[r] + std::uint32_t(kx), wl[r] * wl[W2 + kx]);
    } else {
      const double* wl = &s.w3[l * W3];
      const std::uint32_t* il = &s.i3[l * W3];
      for (int k = 0; k < W3; ++k)
        fn(il[k], wl[k]);
    }
  };

  // The rows' nodes as 4-wide vectors (x, y, z, 0), one load or store per node at the node's own
  // 32-byte boundary: a node another marker just wrote is then read back whole from the store
  // buffer (a wider access across two nodes would wait for the write to reach the cache). The
  // weights factor per row: the W x weights (times the marker's vector, for a spreading) once per
  // marker, the row weight w_z w_y once per row; the sums are those of the general path in another
  // order (round-off apart).
  using V4 = double __attribute__((vector_size(32)));
  auto load4 = [](const double* p) {
    V4 v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
  };
  auto store4 = [](double* p, V4 v) { __builtin_memcpy(p, &v, sizeof v); };
  // base[node] += w gv over the stencil of marker l: per node (w_z w_y) (w_x gv), one multiply-add.
  auto spread4 = [&](double* base, std::size_t l, const double* gv) {
    if (!rows) {
      for_stencil(l, [&](std::uint32_t i, double wk) {
        double* p = base + 4 * std::size_t(i);
#pragma omp simd
        for (int a = 0; a < 4; ++a)
          p[a] += wk * gv[a];
      });
      return;
    }
    const V4 g = {gv[0], gv[1], gv[2], gv[3]};
    const double* wl = &s.w3[l * (W2 + W)];
    const std::uint32_t* il = &s.i3[l * W2];
    V4 gx[W];
    for (int kx = 0; kx < W; ++kx)
      gx[kx] = wl[W2 + kx] * g;
    for (int r = 0; r < W2; ++r) {
      double* p = base + 4 * std::size_t(il[r]);
      const double wr = wl[r];
#pragma GCC unroll 4
      for (int kx = 0; kx < W; ++kx)
        store4(p + 4 * kx, load4(p + 4 * kx) + wr * gx[kx]);
    }
  };
  // acc = sum w u over the stencil of marker l: per row sum_x w_x u, weighted by the row's w_z w_y
  // into three partial sums (rows r mod 3: shorter chains of dependent additions), added at the end.
  auto interpolate4 = [&](std::size_t l, double(&acc)[4]) {
    if (!rows) {
      for_stencil(l, [&](std::uint32_t i, double wk) {
        const double* p = u4 + 4 * std::size_t(i);
#pragma omp simd
        for (int a = 0; a < 4; ++a)
          acc[a] += wk * p[a];
      });
      return;
    }
    const double* wl = &s.w3[l * (W2 + W)];
    const std::uint32_t* il = &s.i3[l * W2];
    V4 wx[W];
    for (int kx = 0; kx < W; ++kx)
      wx[kx] = V4{1.0, 1.0, 1.0, 1.0} * wl[W2 + kx];
    V4 sum[3] = {V4{0.0, 0.0, 0.0, 0.0}, V4{0.0, 0.0, 0.0, 0.0}, V4{0.0, 0.0, 0.0, 0.0}};
#pragma GCC unroll 16
    for (int r = 0; r < W2; ++r) {
      const double* p = u4 + 4 * std::size_t(il[r]);
      V4 row = wx[0] * load4(p);
#pragma GCC unroll 4
      for (int kx = 1; kx < W; ++kx)
        row += wx[kx] * load4(p + 4 * kx);
      sum[r % 3] += wl[r] * row;
    }
    const V4 t = sum[0] + sum[1] + sum[2];
    for (int a = 0; a < 4; ++a)
      acc[a] += t[a];
  };

  // The marker arrays of [first, last) (restrict: the loops below then keep them in registers
  // instead of reloading them after each store).
  double* __restrict ui[3] = {m.u_interp[0].data() + first, m.u_interp[1].data() + first,
                              m.u_interp[2].data() + first};
  const double* __restrict ut[3] = {m.u_target[0].data() + first, m.u_target[1].data() + first,
                                    m.u_target[2].data() + first};
  double* __restrict fl[3] = {m.force[0].data() + first, m.force[1].data() + first,
                              m.force[2].data() + first};
  const double* __restrict area = m.area.data() + first;
  // The interpolation, then the no-slip error over the markers in their order (its sums a chain
  // of their own, out of the stencils' loop).
  auto interpolate = [&](double& emax, double& esum) {
    for (std::size_t l = 0; l < count; ++l) {
      double acc[4] = {0.0, 0.0, 0.0, 0.0};
      interpolate4(l, acc);
      ui[0][l] = acc[0];
      ui[1][l] = acc[1];
      ui[2][l] = acc[2];
    }
    double e_max = 0.0, e_sum = 0.0;
    for (std::size_t l = 0; l < count; ++l) {
      const double ex = ut[0][l] - ui[0][l], ey = ut[1][l] - ui[1][l], ez = ut[2][l] - ui[2][l];
      const double e2 = ex * ex + ey * ey + ez * ez;
      e_sum += e2;
      e_max = std::max(e_max, e2);
    }
    emax = std::sqrt(e_max);
    esum = e_sum;
  };

  // The sweeps update the block's velocity only (u += response S dF); the force density is
  // f += S F = (u - u_gathered)/response, taken by the scatter (block_forcing.hpp).
  BlockForcingResult r;
  for (int it = 0;; ++it) {
    if (it == cfg.max_iterations && !cfg.measure_final_error)
      break;
    interpolate(r.max_error, r.sum_sq_error);
    if (it == cfg.max_iterations || r.max_error < cfg.tolerance)
      break;
    // dF = (U_target - U)/response; F += dF; u += response S dF: the markers' vectors response
    // dF A/h^2 in one loop over the markers, then their spreading.
    double* __restrict gv4 = s.gv.data();
#pragma omp simd
    for (std::size_t l = 0; l < count; ++l) {
      const double dfx = (ut[0][l] - ui[0][l]) * inv_response;
      const double dfy = (ut[1][l] - ui[1][l]) * inv_response;
      const double dfz = (ut[2][l] - ui[2][l]) * inv_response;
      fl[0][l] += dfx;
      fl[1][l] += dfy;
      fl[2][l] += dfz;
      const double scale = area[l] * area_to_volume * cfg.response;
      gv4[4 * l] = dfx * scale;
      gv4[4 * l + 1] = dfy * scale;
      gv4[4 * l + 2] = dfz * scale;
      gv4[4 * l + 3] = 0.0;
    }
    for (std::size_t l = 0; l < count; ++l)
      spread4(u4, l, gv4 + 4 * l);
    ++r.iterations;
  }
  return r;
}

// The scatter at one grid value: the force takes the velocity change over the response (the
// forcing's f += S F, block_forcing.hpp), then the velocity its new value v. With FMA, as one fused
// multiply-add, written out so that it is scatter4's arithmetic whatever the compiler's
// contraction setting (GCC contracted the plain expression into the same instruction).
template <class Real>
inline void scatter_value(Real& u, Real& f, double v, double inv_response) {
#if defined(__FMA__)
  f = Real(std::fma(v - double(u), inv_response, double(f)));
#else
  f = Real(double(f) + (v - double(u)) * inv_response);
#endif
  u = Real(v);
}

#if LBMIX_BLOCK_AVX
// Four consecutive cells of a run at once (the block's nodes are 4 doubles: u, v, w, 0): the three
// velocity lines transposed into four nodes (gather), four nodes into the three lines (scatter),
// with the scatter_value arithmetic on each lane (the same fused multiply-add: the same bits). The
// scalar loops moved one value at a time, 7 (gather) and 12 (scatter) memory operations a cell.
inline void gather4(const double* gu, const double* gv, const double* gw, double* node) {
  const __m256d a = _mm256_loadu_pd(gu), b = _mm256_loadu_pd(gv), c = _mm256_loadu_pd(gw),
                d = _mm256_setzero_pd();
  const __m256d t0 = _mm256_unpacklo_pd(a, b), t1 = _mm256_unpackhi_pd(a, b); // u0 v0 u2 v2, u1 v1 u3 v3
  const __m256d t2 = _mm256_unpacklo_pd(c, d), t3 = _mm256_unpackhi_pd(c, d); // w0 0 w2 0, w1 0 w3 0
  _mm256_store_pd(node, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_store_pd(node + 4, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_store_pd(node + 8, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_store_pd(node + 12, _mm256_permute2f128_pd(t1, t3, 0x31));
}

inline void scatter4(const GridView<double>& g, std::size_t c, const double* node, double inv_response) {
  const __m256d n0 = _mm256_load_pd(node), n1 = _mm256_load_pd(node + 4), n2 = _mm256_load_pd(node + 8),
                n3 = _mm256_load_pd(node + 12);
  const __m256d t0 = _mm256_unpacklo_pd(n0, n1), t1 = _mm256_unpackhi_pd(n0, n1); // u0 u1 w0 w1, v0 v1 . .
  const __m256d t2 = _mm256_unpacklo_pd(n2, n3), t3 = _mm256_unpackhi_pd(n2, n3); // u2 u3 w2 w3, v2 v3 . .
  const __m256d v[3] = {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
                        _mm256_permute2f128_pd(t0, t2, 0x31)};
  const __m256d inv = _mm256_set1_pd(inv_response);
  for (int a = 0; a < 3; ++a) {
    double* pu = g.u[a] + c;
    double* pf = g.force[a] + c;
    const __m256d old = _mm256_loadu_pd(pu);
    _mm256_storeu_pd(pf, _mm256_fmadd_pd(_mm256_sub_pd(v[a], old), inv, _mm256_loadu_pd(pf)));
    _mm256_storeu_pd(pu, v[a]);
  }
}
#endif

template <class Real, class Fn>
void for_block(const GridView<Real>& g, const GridBlock& b, Fn&& fn) {
  std::size_t k = 0;
  for (int z = 0; z < b.n[2]; ++z) {
    const int gz = g.periodic[2] ? wrap(b.lo[2] + z, g.n[2]) : b.lo[2] + z;
    for (int y = 0; y < b.n[1]; ++y) {
      const int gy = g.periodic[1] ? wrap(b.lo[1] + y, g.n[1]) : b.lo[1] + y;
      const std::size_t row = g.index(0, gy, gz);
      for (int x = 0; x < b.n[0]; ++x, ++k) {
        const int gx = g.periodic[0] ? wrap(b.lo[0] + x, g.n[0]) : b.lo[0] + x;
        fn(k, row + std::size_t(gx));
      }
    }
  }
}

} // namespace

void GridBlock::reshape(const std::array<int, 3>& lo_, const std::array<int, 3>& n_) {
  const std::size_t size_ = std::size_t(n_[0]) * std::size_t(n_[1]) * std::size_t(n_[2]);
  // Grown only: a resize down and up again would clear the regrown part each time (the gather
  // writes every node it needs anyway). A growth beyond the capacity frees the old array first (its
  // values are not needed: no copy, and the two never held at once) and leaves a quarter more room,
  // so that a block whose box varies a little (a rotating body's) is not reallocated step after step.
  const std::size_t need = 4 * size_;
  if (u.size() < need) {
    if (u.capacity() < need) {
      decltype(u)().swap(u);
      u.reserve(need + need / 4);
    }
    u.resize(need);
  }
  lo = lo_; // after the allocation (which may throw)
  n = n_;
}

void GridBlock::reshape(const std::array<int, 6>& box) {
  reshape({box[0], box[2], box[4]}, {box[1] - box[0] + 1, box[3] - box[2] + 1, box[5] - box[4] + 1});
}

void support_runs(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                  const std::array<int, 6>& box, const SupportShape& shape, std::vector<BlockRun>& out) {
  const auto& c = shape.centre;
  std::array<bool, 3> full{};
  for (int a = 0; a < 3; ++a)
    full[a] = periodic[a] && box[2 * a + 1] - box[2 * a] + 1 >= n[a];
  const int nbx = box[1] - box[0] + 1, nby = box[3] - box[2] + 1;
  const double R2 = shape.ball_radius * shape.ball_radius, S2 = shape.surface_radius * shape.surface_radius;
  const double reach = shape.reach;
  const bool surface = shape.surface_radius > 0.0;
  const std::size_t plane = std::size_t(n[0]) * std::size_t(n[1]);
  // The half chords of a plane's rows, kChunk rows at a time in one vector loop (two square roots a
  // row, whose latency a row-by-row loop waited for), then the rows' runs. Rows without a chord get
  // h < 0. The wrapped y and z are stepped along with y and z (a modulo is a division).
  constexpr int kChunk = 32;
  double hc[kChunk];
  int wz = wrap(box[4], n[2]);
  for (int z = box[4]; z <= box[5]; ++z, wz = wz + 1 == n[2] ? 0 : wz + 1) {
    double dz = z - c[2];
    if (full[2])
      dz -= n[2] * std::round(dz / n[2]);
    const double ez = std::max(0.0, std::abs(dz) - reach);
    const std::size_t plane_start = std::size_t(wz) * plane;
    int wy = wrap(box[2], n[1]) - 1;
    for (int y0 = box[2]; y0 <= box[3]; y0 += kChunk) {
      const int m = std::min(kChunk, box[3] - y0 + 1);
      // The half chord: within the ball |dx| <= sqrt(R^2 - dy^2 - dz^2); within the cube sum
      // max(0, |dx| - reach)^2 <= S^2 - ey^2 - ez^2 (ey, ez the row's distances less the reach).
#pragma omp simd
      for (int j = 0; j < m; ++j) {
        double dy = (y0 + j) - c[1];
        if (full[1])
          dy -= n[1] * std::round(dy / n[1]);
        const double q = R2 - dy * dy - dz * dz;
        double h = q >= 0.0 ? std::sqrt(std::max(q, 0.0)) : -1.0;
        const double ey = std::max(0.0, std::abs(dy) - reach);
        const double qs = S2 - ey * ey - ez * ez;
        if (surface && qs >= 0.0)
          h = std::max(h, reach + std::sqrt(std::max(qs, 0.0)));
        hc[j] = h;
      }
      for (int j = 0; j < m; ++j) {
        const int y = y0 + j;
        wy = wy + 1 == n[1] ? 0 : wy + 1;
        const double h = hc[j];
        if (h < 0.0)
          continue;
        const std::size_t row = std::size_t(wy) * std::size_t(n[0]) + plane_start;
        const std::uint32_t local_row =
            std::uint32_t(nbx) * (std::uint32_t(y - box[2]) + std::uint32_t(nby) * std::uint32_t(z - box[4]));
        // Emits the unwrapped x range [x0, x1] of the box, split where it crosses a periodic x face.
        auto emit = [&](int x0, int x1) {
          while (x0 <= x1) {
            const int gx = periodic[0] ? wrap(x0, n[0]) : x0;
            const int len = std::min(x1 - x0 + 1, n[0] - gx);
            out.push_back(
                {row + std::size_t(gx), local_row + std::uint32_t(x0 - box[0]), std::uint32_t(len)});
            x0 += len;
          }
        };
        int lo = int(std::ceil(c[0] - h)), hi = int(std::floor(c[0] + h));
        if (lo > hi)
          continue; // no cell of the row lies within the shape (a chord shorter than a cell)
        if (!full[0]) {
          lo = std::max(lo, box[0]);
          hi = std::min(hi, box[1]);
          if (lo <= hi)
            emit(lo, hi);
        } else if (hi - lo + 1 >= n[0])
          emit(0, n[0] - 1); // (the box is [0, n) along x)
        else {
          const int wl = wrap(lo, n[0]), wh = wrap(hi, n[0]);
          if (wl <= wh)
            emit(wl, wh);
          else { // the chord crosses the face: two pieces, in ascending x
            emit(0, wh);
            emit(wl, n[0] - 1);
          }
        }
      }
    }
  }
}

std::array<int, 6> clamp_box(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                             std::array<int, 6> box) {
  for (std::size_t a = 0; a < 3; ++a) {
    int& lo = box[2 * a];
    int& hi = box[2 * a + 1];
    if (!periodic[a]) {
      lo = std::max(lo, 0);
      hi = std::min(hi, n[a] - 1);
    } else if (hi - lo + 1 >= n[a]) {
      lo = 0;
      hi = n[a] - 1;
    }
  }
  return box;
}

std::array<int, 6> support_box(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                               const std::array<double, 3>& centre, double r) {
  std::array<int, 6> b{};
  for (std::size_t a = 0; a < 3; ++a) {
    b[2 * a] = int(std::floor(centre[a] - r));
    b[2 * a + 1] = int(std::ceil(centre[a] + r));
  }
  return clamp_box(n, periodic, b);
}

template <class Real>
void GridBlock::gather(const GridView<Real>& g) {
  for_block(g, *this, [&](std::size_t k, std::size_t i) {
    for (int a = 0; a < 3; ++a)
      u[4 * k + std::size_t(a)] = double(g.u[a][i]);
    u[4 * k + 3] = 0.0;
  });
}

template <class Real>
void GridBlock::scatter(const GridView<Real>& g) const {
  const double inv_response = 1.0 / response;
  for_block(g, *this, [&](std::size_t k, std::size_t i) {
    for (int a = 0; a < 3; ++a)
      scatter_value(g.u[a][i], g.force[a][i], u[4 * k + std::size_t(a)], inv_response);
  });
}

template <class Real>
void GridBlock::gather(const GridView<Real>& g, const BlockRun* runs, std::size_t n_runs) {
  for (std::size_t r = 0; r < n_runs; ++r) {
    // The grid lines of a run a few runs ahead (short scattered runs: the hardware prefetchers do
    // not find them); speed only.
    if (r + 4 < n_runs)
      for (int a = 0; a < 3; ++a) {
        const std::size_t c4 = runs[r + 4].cell, last = c4 + runs[r + 4].count - 1;
        __builtin_prefetch(g.u[a] + c4, 0);
        __builtin_prefetch(g.u[a] + last, 0);
        __builtin_prefetch(g.force[a] + c4, 1); // for the scatter, which reads and writes it
        __builtin_prefetch(g.force[a] + last, 1);
      }
    const std::size_t c = runs[r].cell;
    double* bu = u.data() + 4 * std::size_t(runs[r].offset);
    std::uint32_t k = 0;
#if LBMIX_BLOCK_AVX
    if constexpr (std::is_same_v<Real, double>)
      for (; k + 4 <= runs[r].count; k += 4)
        gather4(g.u[0] + c + k, g.u[1] + c + k, g.u[2] + c + k, bu + 4 * k);
#endif
    for (; k < runs[r].count; ++k) {
      bu[4 * k] = double(g.u[0][c + k]);
      bu[4 * k + 1] = double(g.u[1][c + k]);
      bu[4 * k + 2] = double(g.u[2][c + k]);
      bu[4 * k + 3] = 0.0;
    }
  }
}

template <class Real>
void GridBlock::scatter(const GridView<Real>& g, const BlockRun* runs, std::size_t n_runs) const {
  const double inv_response = 1.0 / response;
  for (std::size_t r = 0; r < n_runs; ++r) {
    // The force lines of a run a few runs ahead again (the gather's prefetch of them may have been
    // evicted during the sweeps; 3 % of the forcing without it); speed only.
    if (r + 4 < n_runs)
      for (int a = 0; a < 3; ++a) {
        const std::size_t c4 = runs[r + 4].cell, last = c4 + runs[r + 4].count - 1;
        __builtin_prefetch(g.force[a] + c4, 1);
        __builtin_prefetch(g.force[a] + last, 1);
      }
    const std::size_t c = runs[r].cell;
    const double* bu = u.data() + 4 * std::size_t(runs[r].offset);
    std::uint32_t k = 0;
#if LBMIX_BLOCK_AVX
    if constexpr (std::is_same_v<Real, double>)
      for (; k + 4 <= runs[r].count; k += 4)
        scatter4(g, c + k, bu + 4 * k, inv_response);
#endif
    for (; k < runs[r].count; ++k)
      for (int a = 0; a < 3; ++a)
        scatter_value(g.u[a][c + k], g.force[a][c + k], bu[4 * k + std::size_t(a)], inv_response);
  }
}

template void GridBlock::gather<double>(const GridView<double>&, const BlockRun*, std::size_t);
template void GridBlock::gather<float>(const GridView<float>&, const BlockRun*, std::size_t);
template void GridBlock::scatter<double>(const GridView<double>&, const BlockRun*, std::size_t) const;
template void GridBlock::scatter<float>(const GridView<float>&, const BlockRun*, std::size_t) const;
template void GridBlock::gather<double>(const GridView<double>&);
template void GridBlock::gather<float>(const GridView<float>&);
template void GridBlock::scatter<double>(const GridView<double>&) const;
template void GridBlock::scatter<float>(const GridView<float>&) const;

BlockForcingResult block_direct_forcing(const std::array<int, 3>& grid_n, const std::array<bool, 3>& periodic,
                                        double spacing, Kernel kernel, GridBlock& block, MarkerSet& m,
                                        std::size_t first, std::size_t last, const ForcingConfig& cfg,
                                        BlockForcingScratch& scratch) {
  if (!(cfg.response > 0.0))
    throw std::invalid_argument("ibm::block_direct_forcing: response must be > 0");
  if (first > last || last > m.size())
    throw std::invalid_argument("ibm::block_direct_forcing: marker range outside the set");
  block.response = cfg.response; // for the scatter: f += (u - u_gathered)/response
  return detail::with_kernel(kernel, [&]<Kernel K>() {
    return forcing_k<K>(grid_n, periodic, spacing, block, m, first, last, cfg, scratch);
  });
}

} // namespace lbmix::ibm
