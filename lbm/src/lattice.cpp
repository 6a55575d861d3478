#include "lbm/lattice.hpp"

#include "collision.hpp"
#include "row_lanes.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <omp.h>
#include <stdexcept>
#include <vector>

namespace lbmix::lbm {

using d3q19::Q;

namespace detail {
template <class Real>
CollisionParams<Real> make_params(const CollisionConfig& c) {
  CollisionParams<Real> p{};
  const double wp = 1.0 / c.tau;
  // Lambda = (1/w+ - 1/2)(1/w- - 1/2)
  const double w_magic = 1.0 / (c.magic / (c.tau - 0.5) + 0.5);
  const double wm = c.kind == CollisionKind::TRT ? w_magic : wp;
  p.omega_plus = Real(wp);
  p.omega_minus = Real(wm);
  // Moment order of collision.hpp: rho e eps jx qx jy qy jz qz 3pxx 3pixx pww piww pxy pyz pxz mx my mz.
  const auto& r = c.mrt;
  const double sq = r.s_q > 0.0 ? r.s_q : w_magic;
  const double sm = r.s_m > 0.0 ? r.s_m : w_magic;
  const double s[Q] = {1.0,    r.s_e, r.s_eps, 1.0, sq, 1.0, sq, 1.0, sq, wp,
                       r.s_pi, wp,    r.s_pi,  wp,  wp, wp,  sm, sm,  sm};
  for (int k = 0; k < Q; ++k)
    p.s[k] = Real(s[k]);
  return p;
}
template CollisionParams<float> make_params<float>(const CollisionConfig&);
template CollisionParams<double> make_params<double>(const CollisionConfig&);
} // namespace detail

namespace {

// The address of element k of an array from q, for a prefetch: the integer sum, so that no pointer
// outside the array is formed (a prefetch ahead may point past its end).
template <class Real>
inline const void* element_address(const Real* q, std::ptrdiff_t k) {
  return reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(q) +
                                       std::uintptr_t(k) * sizeof(Real));
}

// Where one population of cell (x,y,z) comes from (read) or goes to (write) in the odd (neighbour)
// step of the AA pattern, boundaries applied. `offset` is an index into the population array,
// `add` the moving-wall term.
struct Link {
  std::ptrdiff_t offset;
  double add;
};

struct Geometry {
  int n[3];
  bool periodic[3];
  std::array<std::array<double, 3>, 6> wall_velocity;
  std::size_t stride;
  std::size_t index(int x, int y, int z) const {
    return std::size_t(x) + std::size_t(n[0]) * (std::size_t(y) + std::size_t(n[1]) * std::size_t(z));
  }
  // Resolves the neighbour p + sign*c_i: wraps periodic axes; returns false if it lies behind a
  // wall, with the wall velocity (first wall found in the order z, y, x, for edge links).
  bool neighbour(const int (&p)[3], int i, int sign, int (&q)[3], std::array<double, 3>& uw) const {
    bool inside = true;
    for (int a = 2; a >= 0; --a) {
      q[a] = p[a] + sign * d3q19::c[i][a];
      if (q[a] < 0 || q[a] >= n[a]) {
        if (periodic[a]) {
          q[a] = (q[a] + n[a]) % n[a];
        } else if (inside) {
          inside = false;
          uw = wall_velocity[2 * a + (q[a] < 0 ? 0 : 1)];
        }
      }
    }
    return inside;
  }
  // Odd step, read of direction i at cell p: slot opposite(i) at p - c_i, or, behind a wall, the
  // cell's own slot i (its post-collision population heading into the wall) plus 6 w_i c_i.u_w.
  Link read(const int (&p)[3], int i) const {
    int q[3];
    std::array<double, 3> uw{};
    if (neighbour(p, i, -1, q, uw))
      return {std::ptrdiff_t(d3q19::opposite[i] * stride + index(q[0], q[1], q[2])), 0.0};
    const double cu = d3q19::c[i][0] * uw[0] + d3q19::c[i][1] * uw[1] + d3q19::c[i][2] * uw[2];
    return {std::ptrdiff_t(i * stride + index(p[0], p[1], p[2])), 6.0 * d3q19::w[i] * cu};
  }
  // Odd step, write of direction i from cell p: slot i at p + c_i, or, behind a wall, reflected
  // into the cell's own slot opposite(i) minus 6 w_i c_i.u_w.
  Link write(const int (&p)[3], int i) const {
    int q[3];
    std::array<double, 3> uw{};
    if (neighbour(p, i, +1, q, uw))
      return {std::ptrdiff_t(i * stride + index(q[0], q[1], q[2])), 0.0};
    const double cu = d3q19::c[i][0] * uw[0] + d3q19::c[i][1] * uw[1] + d3q19::c[i][2] * uw[2];
    return {std::ptrdiff_t(d3q19::opposite[i] * stride + index(p[0], p[1], p[2])), -6.0 * d3q19::w[i] * cu};
  }
};

template <class Real>
Geometry make_geometry(const LatticeConfig& cfg, std::size_t stride) {
  Geometry g{};
  for (int a = 0; a < 3; ++a) {
    g.n[a] = cfg.size[a];
    g.periodic[a] = cfg.boundaries.periodic(a);
  }
  for (int f = 0; f < 6; ++f)
    g.wall_velocity[f] = cfg.boundaries.faces[f].velocity;
  g.stride = stride;
  return g;
}

// Whether a link pattern writes population i to the location it reads population opposite(i) from,
// for every i, without wall terms: true of the local step and of the neighbour step's interior and
// periodic links (the AA pattern's cell reads and writes one location per array), not of the
// bounce-back links. Such a pattern's writes are addressed through the reads' offsets
// (collide_cells' Paired): 19 pointers a cell instead of 38, fewer of them reloaded from the stack
// in the vector loop (the same locations: the same bits).
inline bool is_paired(const std::ptrdiff_t (&so)[Q], const std::ptrdiff_t (&wo)[Q], bool shift) {
  if (shift)
    return false;
  for (int i = 0; i < Q; ++i)
    if (wo[i] != so[d3q19::opposite[i]])
      return false;
  return true;
}

template <class Real, class Op, bool Force, bool StoreU, bool Shift, bool Paired>
inline void collide_cells(Real* f, const std::ptrdiff_t (&so)[Q], const Real (&sa)[Q],
                          const std::ptrdiff_t (&wo)[Q], const Real (&wa)[Q], std::ptrdiff_t x0,
                          std::ptrdiff_t x1, const Real* fx, const Real* fy, const Real* fz, Real* ux,
                          Real* uy, Real* uz, const detail::CollisionParams<Real>& p);

// One row segment [x0, x1) of cells that share the same link pattern: population i of cell x is
// read from f[so[i] + x] + sa[i] and written to f[wo[i] + x] (plus wa[i]); `shift`: whether any
// sa[i] or wa[i] is not 0 (most links carry no wall term: all but those of a moving wall; those
// segments skip the 38 additions of zeros per cell, the same values: populations are never -0;
// decided once per link pattern, a scan of the terms per segment cost a few per cent of the
// neighbour step). In-place safe: the
// set of locations a cell reads is exactly the set it writes, and no two cells share one. With
// `rest`, the cells past the segment's last whole vector of cells from x0 are left to it
// (row_lanes.hpp; none where it packs nothing). Inlined into the row step always (GCC's choice varied with
// the code around it, and the float step ran a few per cent slower with a call).
template <class Real, class Op, bool Force, bool StoreU>
LBMIX_KERNEL_INLINE void collide_segment(Real* f, const std::ptrdiff_t (&so)[Q], const Real (&sa)[Q],
                                         const std::ptrdiff_t (&wo)[Q], const Real (&wa)[Q], bool shift,
                                         bool paired, std::ptrdiff_t x0, std::ptrdiff_t x1, const Real* fx,
                                         const Real* fy, const Real* fz, Real* ux, Real* uy, Real* uz,
                                         const detail::CollisionParams<Real>& p, std::ptrdiff_t prefetch,
                                         detail::RowLanes<Real>* rest = nullptr) {
  // Four cache lines of cells at a time; before each, the lines `prefetch` elements ahead in the 19
  // population streams (with intent to write: a step writes back the lines it reads, slot i of
  // the cells it reads slot opposite(i) of) and the force streams.
  constexpr std::ptrdiff_t line = 64 / std::ptrdiff_t(sizeof(Real));
  const bool fetch = prefetch > 0 && x1 - x0 > line; // not for the single face cells of a row
  if (rest) {
    constexpr std::ptrdiff_t lanes = detail::RowLanes<Real>::width;
    const std::ptrdiff_t whole = x0 + (x1 - x0) / lanes * lanes;
    if (whole < x1)
      rest->add(so, sa, wo, wa, shift, whole, int(x1 - whole));
    x1 = whole;
  }
  constexpr std::ptrdiff_t chunk = 4 * line; // four lines of cells per call (fewer loop tails)
  for (std::ptrdiff_t xc = x0; xc < x1; xc += chunk) {
    const std::ptrdiff_t xe = std::min(x1, xc + chunk);
    if (fetch)
      for (std::ptrdiff_t k = xc + prefetch; k < xe + prefetch; k += line) {
        for (int i = 0; i < Q; ++i)
          __builtin_prefetch(element_address(f, so[i] + k), 1);
        if constexpr (Force) {
          __builtin_prefetch(element_address(fx, k), 0);
          __builtin_prefetch(element_address(fy, k), 0);
          __builtin_prefetch(element_address(fz, k), 0);
        }
      }
    if (shift)
      collide_cells<Real, Op, Force, StoreU, true, false>(f, so, sa, wo, wa, xc, xe, fx, fy, fz, ux, uy, uz,
                                                          p);
    else if (paired)
      collide_cells<Real, Op, Force, StoreU, false, true>(f, so, sa, wo, wa, xc, xe, fx, fy, fz, ux, uy, uz,
                                                          p);
    else
      collide_cells<Real, Op, Force, StoreU, false, false>(f, so, sa, wo, wa, xc, xe, fx, fy, fz, ux, uy, uz,
                                                           p);
  }
}

template <class Real, class Op, bool Force, bool StoreU, bool Shift, bool Paired>
inline void collide_cells(Real* f, const std::ptrdiff_t (&so)[Q], const Real (&sa)[Q],
                          const std::ptrdiff_t (&wo)[Q], const Real (&wa)[Q], std::ptrdiff_t x0,
                          std::ptrdiff_t x1, const Real* fx, const Real* fy, const Real* fz, Real* ux,
                          Real* uy, Real* uz, const detail::CollisionParams<Real>& p) {
  static_assert(!(Shift && Paired));
#pragma omp simd
  for (std::ptrdiff_t x = x0; x < x1; ++x) {
    Real g[Q];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i)
      g[i] = Shift ? f[so[i] + x] + sa[i] : f[so[i] + x];
    Real Fx = 0, Fy = 0, Fz = 0;
    if constexpr (Force) {
      Fx = fx[x];
      Fy = fy[x];
      Fz = fz[x];
    }
    Real rho, u, v, w;
    Op::template collide<Real, Force>(g, Fx, Fy, Fz, p, rho, u, v, w);
    if constexpr (StoreU) {
      ux[x] = u;
      uy[x] = v;
      uz[x] = w;
    }
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) {
      if constexpr (Paired)
        f[so[d3q19::opposite[i]] + x] = g[i];
      else
        f[wo[i] + x] = Shift ? g[i] + wa[i] : g[i];
    }
  }
}

} // namespace

template <class Real>
Lattice<Real>::Lattice(const LatticeConfig& cfg) : cfg_(cfg) {
  validate(cfg_);
  nx_ = std::size_t(cfg_.size[0]);
  ny_ = std::size_t(cfg_.size[1]);
  nz_ = std::size_t(cfg_.size[2]);
  n_ = nx_ * ny_ * nz_;
  stride_ = population_stride(n_);
  f_ = AlignedBuffer<Real>(stride_ * Q);
  for (int a = 0; a < 3; ++a) {
    velocity_[a] = AlignedBuffer<Real>(n_);
    if (cfg_.with_force)
      force_[a] = AlignedBuffer<Real>(n_);
  }
  first_touch();
  // The odd-time links by class of cell (the neighbour step, and sample_row's face cells), for
  // lattices at least 3 cells along every axis (thinner ones take them cell by cell).
  if (nx_ >= 3 && ny_ >= 3 && nz_ >= 3) {
    const Geometry geo = make_geometry<Real>(cfg_, stride_);
    links_.resize(27);
    const int n[3] = {cfg_.size[0], cfg_.size[1], cfg_.size[2]};
    for (int k = 0; k < 27; ++k) {
      int p[3];
      for (int a = 0, q = k; a < 3; ++a, q /= 3)
        p[a] = q % 3 == 0 ? 0 : q % 3 == 1 ? 1 : n[a] - 1; // a representative of the class
      const std::ptrdiff_t at =
          std::ptrdiff_t(index(std::size_t(p[0]), std::size_t(p[1]), std::size_t(p[2])));
      CellLinks& l = links_[std::size_t(k)];
      for (int i = 0; i < Q; ++i) {
        const Link r = geo.read(p, i), w = geo.write(p, i);
        l.read[i] = r.offset - at;
        l.read_add[i] = Real(r.add);
        l.write[i] = w.offset - at;
        l.write_add[i] = Real(w.add);
        l.shift = l.shift || r.add != 0.0 || w.add != 0.0;
      }
      l.paired = is_paired(l.read, l.write, l.shift);
    }
  }
}

template <class Real>
void Lattice<Real>::first_touch() {
  // Same static schedule over (z, y) rows as step(), so each thread's pages sit near it.
  const int nz = cfg_.size[2], ny = cfg_.size[1];
  Real* f = f_.data();
#pragma omp parallel for collapse(2) schedule(static)
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y) {
      const std::size_t row = index(0, y, z);
      for (int i = 0; i < Q; ++i)
        for (std::size_t x = 0; x < nx_; ++x)
          f[i * stride_ + row + x] = Real(d3q19::w[i]);
      for (int a = 0; a < 3; ++a) {
        for (std::size_t x = 0; x < nx_; ++x)
          velocity_[a][row + x] = Real(0);
        if (cfg_.with_force)
          for (std::size_t x = 0; x < nx_; ++x)
            force_[a][row + x] = Real(0);
      }
    }
}

template <class Real>
void Lattice<Real>::fill_force(std::array<double, 3> value) {
  if (!cfg_.with_force)
    return;
  const std::ptrdiff_t n = std::ptrdiff_t(n_);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      force_[a][i] = Real(value[a]);
}

template <class Real>
void Lattice<Real>::step() {
  step_impl(nullptr);
}

template <class Real>
void Lattice<Real>::step(const VelocitySample& sample) {
  if (!sample.mask)
    throw std::invalid_argument("Lattice::step: the velocity sample needs a mask");
  step_impl(&sample);
}

template <class Real>
void Lattice<Real>::step_impl(const VelocitySample* sample) {
  const bool force = cfg_.with_force, store = cfg_.store_velocity;
  const int parity = int(time_ % 2);
  const int pf = prefetch_bytes(parity);
  const bool tune = prefetch_tuner() != nullptr;
  const auto t0 = tune ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  switch (cfg_.collision.kind) {
  case CollisionKind::BGK:
  case CollisionKind::TRT:
    if (force)
      store ? run_step<detail::Trt, true, true>(sample, pf) : run_step<detail::Trt, true, false>(sample, pf);
    else
      store ? run_step<detail::Trt, false, true>(sample, pf)
            : run_step<detail::Trt, false, false>(sample, pf);
    break;
  case CollisionKind::MRT:
    if (force)
      store ? run_step<detail::Mrt, true, true>(sample, pf) : run_step<detail::Mrt, true, false>(sample, pf);
    else
      store ? run_step<detail::Mrt, false, true>(sample, pf)
            : run_step<detail::Mrt, false, false>(sample, pf);
    break;
  }
  if (tune)
    prefetch_tuner_.record(parity,
                           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  ++time_;
}

template <class Real>
template <class Op, bool Force, bool StoreU>
void Lattice<Real>::run_step(const VelocitySample* sample, int prefetch_bytes) {
  const auto params = detail::make_params<Real>(cfg_.collision);
  const Geometry geo = make_geometry<Real>(cfg_, stride_);
  const int nx = cfg_.size[0], ny = cfg_.size[1], nz = cfg_.size[2];
  const bool even = (time_ % 2) == 0;
  Real* f = f_.data();
  const Real* fx = Force ? force_[0].data() : nullptr;
  const Real* fy = Force ? force_[1].data() : nullptr;
  const Real* fz = Force ? force_[2].data() : nullptr;
  Real* ux = StoreU ? velocity_[0].data() : nullptr;
  Real* uy = StoreU ? velocity_[1].data() : nullptr;
  Real* uz = StoreU ? velocity_[2].data() : nullptr;

  const std::ptrdiff_t prefetch = std::ptrdiff_t(prefetch_bytes) / std::ptrdiff_t(sizeof(Real));
  // The neighbour step's link patterns (offsets relative to the segment's first cell, wall terms)
  // depend on a row only through its class along y and z (first, interior, last) and on the x
  // segment (first cell, interior, last cell): the lattice's 27 classes (links_). Lattices thinner
  // than 3 cells along an axis compute them per row.
  // A row's packed cells (row_lanes.hpp) collided by the row loop's own code over their local
  // block: population i of lane k at i W + k, no wall terms (the packing adds them).
  using RowRest = detail::RowLanes<Real>;
  std::ptrdiff_t block_links[Q];
  Real no_terms[Q];
  for (int i = 0; i < Q; ++i) {
    block_links[i] = std::ptrdiff_t(i) * RowRest::width;
    no_terms[i] = Real(0);
  }
  auto run_rest = [&](RowRest& rest, std::ptrdiff_t row, const Real* rfx, const Real* rfy, const Real* rfz,
                      Real* rux, Real* ruy, Real* ruz) {
    rest.template run<Force, StoreU>(
        f + row, rfx, rfy, rfz, rux, ruy, ruz,
        [&](Real* g, const Real* gx, const Real* gy, const Real* gz, Real* gu, Real* gv, Real* gw) {
          collide_cells<Real, Op, Force, StoreU, false, false>(g, block_links, no_terms, block_links,
                                                               no_terms, 0, RowRest::width, gx, gy, gz, gu,
                                                               gv, gw, params);
        });
  };
  // The local step (even time) of cells [c0, c0 + count): a cell reads slot i and writes slot
  // opposite(i) of its own index in each array, with no wall terms, so any run of consecutive cells
  // (a row, a plane) is one segment: from its first cell on a 64-byte boundary (where every array's
  // vectors are aligned), the cells before it and the tail packed into vectors of their own
  // (row_lanes.hpp). A run whose start is off the boundary ran 8-19 % slower in the loop (float
  // rows of 152 cells start off it every other row, double rows of 150 most rows); a cell computes
  // the same bits wherever it lies in its vector.
  std::ptrdiff_t local_read[Q], local_write[Q];
  for (int i = 0; i < Q; ++i) {
    local_read[i] = std::ptrdiff_t(i * stride_);
    local_write[i] = std::ptrdiff_t(d3q19::opposite[i] * stride_);
  }
  const bool local_paired =
      is_paired(local_read, local_write, false); // true: slot i written from opposite(i)
  // The force and velocity lines from cell c on (null where the step has none).
  struct Lines {
    const Real *fx, *fy, *fz;
    Real *ux, *uy, *uz;
  };
  auto lines_at = [&](std::ptrdiff_t c) {
    return Lines{Force ? fx + c : nullptr,  Force ? fy + c : nullptr,  Force ? fz + c : nullptr,
                 StoreU ? ux + c : nullptr, StoreU ? uy + c : nullptr, StoreU ? uz + c : nullptr};
  };
  auto local_cells = [&](std::ptrdiff_t c0, std::ptrdiff_t count) {
    const auto [cfx, cfy, cfz, cux, cuy, cuz] = lines_at(c0);
    RowRest rest;
    constexpr std::ptrdiff_t w = RowRest::width;
    const std::ptrdiff_t xa = std::min<std::ptrdiff_t>(count, (w - c0 % w) % w);
    if (xa > 0)
      rest.add(local_read, no_terms, local_write, no_terms, false, 0, int(xa));
    collide_segment<Real, Op, Force, StoreU>(f + c0, local_read, no_terms, local_write, no_terms, false,
                                             local_paired, xa, count, cfx, cfy, cfz, cux, cuy, cuz, params,
                                             prefetch, &rest);
    run_rest(rest, c0, cfx, cfy, cfz, cux, cuy, cuz);
  };
  auto row_step = [&](int y, int z) {
    const std::ptrdiff_t row = std::ptrdiff_t(geo.index(0, y, z));
    const auto [rfx, rfy, rfz, rux, ruy, ruz] = lines_at(row);
    std::ptrdiff_t so[Q], wo[Q];
    Real sa[Q], wa[Q];
    if (even) {
      local_cells(row, nx);
      return;
    }
    // Neighbour step: the first and last cell of a row may wrap or hit a wall along x, the
    // interior cells share one link pattern per row; rows of the same class share the patterns.
    // The two face cells and the interior's tail run together after the interior's whole vectors
    // (row_lanes.hpp). The interior starts at x = 1 whatever the alignment: a start on a 64-byte
    // boundary aligns 9 of the 19 arrays, not all (the 10 with c_x = +-1 stay off it), and its
    // extra cells before it cost as much as it saved (measured).
    if (!links_.empty()) {
      const CellLinks* t = &links_[row_links(y, z)];
      const std::ptrdiff_t x0[3] = {0, 1, nx - 1}, x1[3] = {1, nx - 1, nx};
      RowRest rest;
      for (int k = 0; k < 3; ++k)
        collide_segment<Real, Op, Force, StoreU>(f + row, t[k].read, t[k].read_add, t[k].write,
                                                 t[k].write_add, t[k].shift, t[k].paired, x0[k], x1[k], rfx,
                                                 rfy, rfz, rux, ruy, ruz, params, prefetch, &rest);
      run_rest(rest, row, rfx, rfy, rfz, rux, ruy, ruz);
      return;
    }
    auto segment = [&](int x0, int x1) {
      const int p[3] = {x0, y, z};
      bool shift = false;
      for (int i = 0; i < Q; ++i) {
        const Link r = geo.read(p, i), w = geo.write(p, i);
        so[i] = r.offset - row - x0;
        wo[i] = w.offset - row - x0;
        sa[i] = Real(r.add);
        wa[i] = Real(w.add);
        shift = shift || r.add != 0.0 || w.add != 0.0;
      }
      collide_segment<Real, Op, Force, StoreU>(f + row, so, sa, wo, wa, shift, is_paired(so, wo, shift), x0,
                                               x1, rfx, rfy, rfz, rux, ruy, ruz, params, prefetch);
    };
    if (nx <= 2) {
      for (int x = 0; x < nx; ++x)
        segment(x, x + 1);
    } else {
      segment(0, 1);
      segment(1, nx - 1);
      segment(nx - 1, nx);
    }
  };

  // The step consuming a force field (VelocitySample::reset): after a row's collision, the cells
  // with the reset bit take the sample's force, 8 mask bytes tested at a time (most rows hold none).
  std::uint8_t* reset = Force && sample ? sample->reset : nullptr;
  const Real reset_force[3] = {sample ? Real(sample->force[0]) : Real(0),
                               sample ? Real(sample->force[1]) : Real(0),
                               sample ? Real(sample->force[2]) : Real(0)};
  auto reset_row = [&](int y, int z) {
    const std::size_t row = geo.index(0, y, z);
    std::uint8_t* m = reset + row;
    for (std::size_t x = 0; x < std::size_t(nx); x += 8) {
      const std::size_t e = std::min(x + 8, std::size_t(nx));
      if (e == x + 8) {
        std::uint64_t v;
        std::memcpy(&v, m + x, 8);
        if (!(v & (0x0101010101010101ull * kResetBit)))
          continue;
      }
      for (std::size_t k = x; k < e; ++k)
        if (m[k] & kResetBit) {
          for (int a = 0; a < 3; ++a)
            force_[std::size_t(a)][row + k] = reset_force[a];
          m[k] = std::uint8_t(m[k] & ~kResetBit);
        }
    }
  };
  auto step_row = [&](int y, int z) {
    row_step(y, z);
    if (reset)
      reset_row(y, z);
  };
  // The local step (even time) of a whole plane as one segment (local_cells): rows whose length is
  // not a multiple of a vector leave no cells over in each row.
  auto local_plane = [&](int z) {
    local_cells(std::ptrdiff_t(geo.index(0, 0, z)), std::ptrdiff_t(nx) * ny);
    if (reset)
      for (int y = 0; y < ny; ++y)
        reset_row(y, z);
  };
  // Small lattices run on one thread: the region's start and barrier cost more than the work.
  const bool parallel = n_ > 32768;
  const int threads = parallel ? omp_get_max_threads() : 1;
  // Sampling in the step needs blocks of planes a few planes thick; otherwise sample afterwards.
  const bool fused = sample && nz >= 4 * threads;
  if (!fused) {
    if (even && (!parallel || nz >= 2 * threads)) {
#pragma omp parallel for schedule(static) if (parallel)
      for (int z = 0; z < nz; ++z)
        local_plane(z);
    } else {
#pragma omp parallel for collapse(2) schedule(static) if (parallel)
      for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
          step_row(y, z);
    }
    if (sample)
      sample_all(!even, sample->mask, sample->bits, sample->force_weight, &sample->force, nullptr,
                 velocity_[0].data(), velocity_[1].data(), velocity_[2].data(), sample->whole_chunks);
    return;
  }
  // A step touches the planes z - 1 .. z + 1 of a cell (the odd step reads and writes the
  // neighbours; after the even step the populations arriving at a cell sit in its neighbours), so
  // plane z is final once planes z - 1 .. z + 1 are done and nobody touches it again: inside a
  // thread's block [z0, z1) plane z - 1 is sampled right after plane z, the two end planes (which
  // the neighbouring blocks touch) after the barrier.
  const bool even_after = !even;
  Real* vx = velocity_[0].data();
  Real* vy = velocity_[1].data();
  Real* vz = velocity_[2].data();
  auto sample_plane = [&](int z) {
    for (int y = 0; y < ny; ++y)
      sample_row(y, z, even_after, sample->mask, sample->bits, sample->force_weight, &sample->force, nullptr,
                 vx, vy, vz, sample->whole_chunks);
  };
  // Blocks of planes of equal work, the work of a plane taken from the time it took in the last
  // sampled steps (a running mean): sampled cells cost more than others, and how much more
  // depends on how they lie (long spans in a sphere's ball, scattered cells around an impeller),
  // so measured times balance the threads where a cell count would not (a bed on the floor). The
  // partition decides only who computes a plane, never what is computed: the same bits.
  if (plane_seconds_.size() != std::size_t(nz))
    plane_seconds_.assign(std::size_t(nz), 1.0);
  std::vector<double>& cost = plane_cost_;
  cost.assign(std::size_t(nz) + 1, 0.0);
  for (int z = 0; z < nz; ++z)
    cost[std::size_t(z) + 1] = cost[std::size_t(z)] + plane_seconds_[std::size_t(z)];
  std::vector<int>& block = plane_block_;
  block.assign(std::size_t(threads) + 1, nz);
  block[0] = 0;
  for (int t = 1; t < threads; ++t) {
    const double target = cost[std::size_t(nz)] * t / threads;
    int z = block[std::size_t(t) - 1];
    while (z < nz && cost[std::size_t(z) + 1] <= target)
      ++z;
    block[std::size_t(t)] = z;
  }
  std::vector<double>& took = plane_took_;
  took.assign(std::size_t(nz), 0.0);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num(), T = omp_get_num_threads();
    const int z0 = T == threads ? block[std::size_t(t)] : int(std::int64_t(nz) * t / T),
              z1 = T == threads ? block[std::size_t(t) + 1] : int(std::int64_t(nz) * (t + 1) / T);
    for (int z = z0; z < z1; ++z) {
      const double t0 = omp_get_wtime();
      if (even)
        local_plane(z);
      else
        for (int y = 0; y < ny; ++y)
          step_row(y, z);
      if (z - 1 > z0)
        sample_plane(z - 1);
      took[std::size_t(z)] = omp_get_wtime() - t0;
    }
#pragma omp barrier
    if (z1 > z0)
      sample_plane(z0);
    if (z1 - 1 > z0)
      sample_plane(z1 - 1);
  }
  double total = 0.0;
  for (double t : took)
    total += t;
  if (total > 0.0) // a running mean of each plane's share of the step
    for (std::size_t z = 0; z < std::size_t(nz); ++z)
      plane_seconds_[z] = 0.5 * plane_seconds_[z] + 0.5 * double(nz) * took[z] / total;
}

template <class Real>
void Lattice<Real>::populations(std::size_t idx, Real (&f)[Q]) const {
  populations_at(idx, f, time_ % 2 == 0);
}

template <class Real>
void Lattice<Real>::populations_at(std::size_t idx, Real (&f)[Q], bool even) const {
  if (even) {
    for (int i = 0; i < Q; ++i)
      f[i] = f_[i * stride_ + idx];
    return;
  }
  // After an even (local) step the populations about to stream into this cell sit where the
  // odd step would read them: slot opposite(i) of the neighbour at -c_i. Interior cells take
  // that directly; cells on a face go through the boundary rules.
  const int x = int(idx % nx_), y = int((idx / nx_) % ny_), z = int(idx / (nx_ * ny_));
  if (x > 0 && y > 0 && z > 0 && std::size_t(x) + 1 < nx_ && std::size_t(y) + 1 < ny_ &&
      std::size_t(z) + 1 < nz_) {
    for (int i = 0; i < Q; ++i) {
      const std::ptrdiff_t off =
          d3q19::c[i][0] + std::ptrdiff_t(nx_) * (d3q19::c[i][1] + std::ptrdiff_t(ny_) * d3q19::c[i][2]);
      f[i] = f_[std::size_t(std::ptrdiff_t(d3q19::opposite[i] * stride_ + idx) - off)];
    }
    return;
  }
  const Geometry geo = make_geometry<Real>(cfg_, stride_);
  const int p[3] = {x, y, z};
  for (int i = 0; i < Q; ++i) {
    const Link r = geo.read(p, i);
    f[i] = f_[std::size_t(r.offset)] + Real(r.add);
  }
}

template <class Real>
void Lattice<Real>::set_populations(std::size_t idx, const Real (&f)[Q]) {
  if (time_ % 2 != 0)
    throw std::logic_error("Lattice::set_populations is only defined at even time steps");
  for (int i = 0; i < Q; ++i)
    f_[i * stride_ + idx] = f[i];
}

template <class Real>
Macroscopic<Real> Lattice<Real>::macroscopic(std::size_t idx) const {
  Real f[Q];
  populations(idx, f);
  Real F[3] = {0, 0, 0};
  if (cfg_.with_force)
    for (int a = 0; a < 3; ++a)
      F[a] = force_[a][idx];
  Macroscopic<Real> m{};
  detail::moments(f, F[0], F[1], F[2], m.rho, m.u[0], m.u[1], m.u[2]);
  return m;
}

template <class Real>
void Lattice<Real>::compute_macroscopic(Real* rho, Real* ux, Real* uy, Real* uz, std::array<int, 3> lo,
                                        std::array<int, 3> hi) const {
#pragma omp parallel for collapse(2) schedule(static)
  for (int z = lo[2]; z < hi[2]; ++z)
    for (int y = lo[1]; y < hi[1]; ++y)
      for (int x = lo[0]; x < hi[0]; ++x) {
        const std::size_t idx = index(x, y, z);
        const Macroscopic<Real> m = macroscopic(idx);
        if (rho)
          rho[idx] = m.rho;
        ux[idx] = m.u[0];
        uy[idx] = m.u[1];
        uz[idx] = m.u[2];
      }
}

template <class Real>
void Lattice<Real>::compute_macroscopic(Real* rho, Real* ux, Real* uy, Real* uz, const std::uint8_t* mask,
                                        double force_weight) const {
  sample_all(time_ % 2 == 0, mask, 0xFF, force_weight, nullptr, rho, ux, uy, uz);
}

template <class Real>
void Lattice<Real>::sample_all(bool even, const std::uint8_t* mask, std::uint8_t bits, double force_weight,
                               const std::array<double, 3>* const_force, Real* rho, Real* ux, Real* uy,
                               Real* uz, bool whole_chunks) const {
  const int ny = cfg_.size[1], nz = cfg_.size[2];
#pragma omp parallel for collapse(2) schedule(static) if (n_ > 32768)
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      sample_row(y, z, even, mask, bits, force_weight, const_force, rho, ux, uy, uz, whole_chunks);
}

namespace {
// Cells' values as one machine vector (GCC's vector extensions; any target), and a lane mask: the
// sampling computes a chunk of 8 cells as 8 / lanes such vectors. Without AVX-512, 8 doubles are
// no machine vector: GCC's lowering of a 64-byte vector to two 32-byte halves built each broadcast
// of a scalar (0.5 F, the constant force) through eight stores to the stack and two loads across
// them, which wait for the stores to retire (a quarter of sample_row's samples on Zen 3).
template <class Real>
struct CellVector;
template <>
struct CellVector<double> {
#if defined(__AVX512F__)
  typedef double V __attribute__((vector_size(64)));
  typedef std::int64_t M __attribute__((vector_size(64)));
#else
  typedef double V __attribute__((vector_size(32)));
  typedef std::int64_t M __attribute__((vector_size(32)));
#endif
  using I = std::int64_t;
};
template <>
struct CellVector<float> {
  typedef float V __attribute__((vector_size(32)));
  typedef std::int32_t M __attribute__((vector_size(32)));
  using I = std::int32_t;
};
} // namespace

template <class Real>
void Lattice<Real>::sample_row(int y, int z, bool even, const std::uint8_t* mask, std::uint8_t bits,
                               double force_weight, const std::array<double, 3>* const_force, Real* rho,
                               Real* ux, Real* uy, Real* uz, bool whole_chunks) const {
  const int ny = cfg_.size[1], nz = cfg_.size[2];
  const Real extra = Real(force_weight - 0.5);
  const bool force = cfg_.with_force || const_force;
  const Real cf[3] = {const_force ? Real((*const_force)[0]) : Real(0),
                      const_force ? Real((*const_force)[1]) : Real(0),
                      const_force ? Real((*const_force)[2]) : Real(0)};
  auto force_at = [&](int a, std::size_t idx) { return const_force ? cf[a] : force_[a][idx]; };
  // Where the populations of an interior cell sit (populations(): slot i of the cell itself at
  // even time, slot opposite(i) of the neighbour at -c_i at odd time), once for all cells.
  std::ptrdiff_t slot[Q];
  for (int i = 0; i < Q; ++i) {
    const std::ptrdiff_t off =
        d3q19::c[i][0] + std::ptrdiff_t(nx_) * (d3q19::c[i][1] + std::ptrdiff_t(ny_) * d3q19::c[i][2]);
    slot[i] = even ? std::ptrdiff_t(i) * std::ptrdiff_t(stride_)
                   : std::ptrdiff_t(d3q19::opposite[i]) * std::ptrdiff_t(stride_) - off;
  }
  // One cell on a face at odd time, through populations() and its boundary rules (the sums of
  // macroscopic()).
  auto cell = [&](std::size_t idx) {
    Real f[Q];
    populations_at(idx, f, even);
    Real F[3] = {0, 0, 0};
    if (force)
      for (int a = 0; a < 3; ++a)
        F[a] = force_at(a, idx);
    Macroscopic<Real> m{};
    detail::moments(f, F[0], F[1], F[2], m.rho, m.u[0], m.u[1], m.u[2]);
    if (rho)
      rho[idx] = m.rho;
    Real u[3] = {m.u[0], m.u[1], m.u[2]};
    if (force && extra != Real(0))
      for (int a = 0; a < 3; ++a)
        u[a] += extra * F[a] / m.rho;
    ux[idx] = u[0];
    uy[idx] = u[1];
    uz[idx] = u[2];
  };
  // A span of interior cells [idx, idx + len), vectorised over the cells; per cell the sums of
  // detail::moments in its order, so the same bits as macroscopic().
  // Face cells (odd time) take their class's links, with the wall terms added as populations_at
  // adds them: f[c + offset_i] + add_i.
  const Real* fd = f_.data();
  // The velocity from the sums, (j + F/2)/rho plus (w - 1/2) F/rho for a force weight w: for one
  // cell (Real) or a vector of cells (below).
  auto velocity_of = [&](auto r, auto jx, auto jy, auto jz, auto fx, auto fy, auto fz)
      __attribute__((always_inline)) {
    const auto inv = Real(1) / r;
    auto u0 = (jx + Real(0.5) * fx) * inv, u1 = (jy + Real(0.5) * fy) * inv, u2 = (jz + Real(0.5) * fz) * inv;
    if (force && extra != Real(0)) {
      u0 += extra * fx / r;
      u1 += extra * fy / r;
      u2 += extra * fz / r;
    }
    return std::array<decltype(u0), 3>{u0, u1, u2};
  };
  auto span_with = [&]<bool ConstF, bool Links>(std::size_t idx, std::size_t len, const CellLinks* links) {
    const Real* Fx = ConstF ? nullptr : force_[0].data();
    const Real* Fy = ConstF ? nullptr : force_[1].data();
    const Real* Fz = ConstF ? nullptr : force_[2].data();
    const std::ptrdiff_t* off = Links ? links->read : slot;
    const std::size_t end = idx + len;
#pragma omp simd
    for (std::size_t c = idx; c < end; ++c) {
      Real r, jx, jy, jz;
      detail::moment_sums_of<Real>(
          [&](int i) __attribute__((always_inline)) {
            if constexpr (Links)
              return fd[std::ptrdiff_t(c) + off[i]] + links->read_add[i];
            else
              return fd[std::ptrdiff_t(c) + off[i]];
          },
          r, jx, jy, jz);
      Real fx = Real(0), fy = Real(0), fz = Real(0);
      if (ConstF) {
        fx = cf[0];
        fy = cf[1];
        fz = cf[2];
      } else if (force) {
        fx = Fx[c];
        fy = Fy[c];
        fz = Fz[c];
      }
      const auto u = velocity_of(r, jx, jy, jz, fx, fy, fz);
      if (rho)
        rho[c] = r;
      ux[c] = u[0];
      uy[c] = u[1];
      uz[c] = u[2];
    }
  };
  // Eight consecutive cells from idx as one vector of cells: the sums and operations of span_with
  // per lane; stored where the cell's mask byte has one of `bits`.
  using CV = typename CellVector<Real>::V;
  using CM = typename CellVector<Real>::M;
  using I = typename CellVector<Real>::I;
  constexpr int lanes = int(sizeof(CV) / sizeof(Real));
  static_assert(8 % lanes == 0 && sizeof(CM) == sizeof(CV));
  auto loadv = [](const Real* p) {
    CV v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  auto storev = [&](Real* p, const CM& keep, CV v) {
    v = keep ? v : loadv(p);
    std::memcpy(p, &v, sizeof v);
  };
  auto part_with = [&]<bool ConstF, bool Links>(std::size_t idx, const std::uint8_t* m,
                                                const CellLinks* links) __attribute__((always_inline)) {
    const std::ptrdiff_t* off = Links ? links->read : slot;
    CV r, jx, jy, jz;
    detail::moment_sums_of<CV>(
        [&](int i) __attribute__((always_inline)) {
          CV p = loadv(fd + std::ptrdiff_t(idx) + off[i]);
          if constexpr (Links)
            p += links->read_add[i];
          return p;
        },
        r, jx, jy, jz);
    CV fx = {}, fy = {}, fz = {};
    if (ConstF) {
      fx += cf[0];
      fy += cf[1];
      fz += cf[2];
    } else if (force) {
      fx = loadv(force_[0].data() + idx);
      fy = loadv(force_[1].data() + idx);
      fz = loadv(force_[2].data() + idx);
    }
    const auto u = velocity_of(r, jx, jy, jz, fx, fy, fz);
    if (whole_chunks) {
      // Every cell of the chunk (VelocitySample::whole_chunks): no load of the old values, whose
      // lines the blend below waits for where the array is not in cache.
      if (rho)
        std::memcpy(rho + idx, &r, sizeof(CV));
      std::memcpy(ux + idx, &u[0], sizeof(CV));
      std::memcpy(uy + idx, &u[1], sizeof(CV));
      std::memcpy(uz + idx, &u[2], sizeof(CV));
      return;
    }
    CM keep;
    for (int k = 0; k < lanes; ++k)
      keep[k] = (m[k] & bits) ? I(-1) : I(0);
    if (rho)
      storev(rho + idx, keep, r);
    storev(ux + idx, keep, u[0]);
    storev(uy + idx, keep, u[1]);
    storev(uz + idx, keep, u[2]);
  };
  auto chunk_with = [&]<bool ConstF, bool Links>(std::size_t idx, const std::uint8_t* m,
                                                 const CellLinks* links) {
    for (int p = 0; p < 8; p += lanes)
      part_with.template operator()<ConstF, Links>(idx + std::size_t(p), m + p, links);
  };
  auto span = [&](std::size_t idx, std::size_t len, const CellLinks* links = nullptr) {
    if (const_force) {
      if (links)
        span_with.template operator()<true, true>(idx, len, links);
      else
        span_with.template operator()<true, false>(idx, len, nullptr);
    } else {
      if (links)
        span_with.template operator()<false, true>(idx, len, links);
      else
        span_with.template operator()<false, false>(idx, len, nullptr);
    }
  };
  const std::size_t row = index(0, y, z);
  // A row whose cells all take the interior slots: every row at even time, else one off the y and z
  // faces (this row's, and the next row's for the prefetch below).
  auto interior = [&](int yy) { return even || (yy > 0 && z > 0 && yy + 1 < ny && z + 1 < nz); };
  const bool interior_row = interior(y);
  const CellLinks* links = links_.empty() ? nullptr : &links_[row_links(y, z)];
  // Cell x of the row through its class's links (odd time: an x face or a face row), or through
  // populations() on a lattice too thin for the link table.
  auto face = [&](std::size_t c) {
    if (!links)
      cell(row + c);
    else
      span(row + c, 1, &links[c == 0 ? 0 : c + 1 == nx_ ? 2 : 1]);
  };
  // Rows of at least 8 cells with the links of their interior: in chunks of 8 consecutive cells,
  // every chunk that holds a sampled cell computed whole as one vector of cells (per cell the sums
  // and the operations of the span, so the same bits), its sampled cells stored (the others keep
  // their values; with whole_chunks all stored); the last chunk ends at the row's last such cell,
  // overlapping the one before
  // (whose cells it computes again, to the same values). At odd time the x face cells after.
  const std::size_t lo_all = even ? 0 : 1, hi_all = even ? nx_ : nx_ - 1;
  if ((interior_row || links) && hi_all >= lo_all + 8) {
    const CellLinks* body = interior_row ? nullptr : &links[1];
    const std::uint64_t any = 0x0101010101010101ull * bits;
    // The next row's lines, one row ahead (speed only): the sampled cells lie in short scattered
    // spans (a sphere's support crosses a row in 2-3 chunks), which the hardware prefetchers do not
    // follow, and the planes just stepped have mostly left the core's cache; a sampled chunk's 19
    // population lines (38 where it straddles lines) and its force lines are asked for while the
    // chunk at the same x in this row is computed (a support's rows y and y + 1 hold nearly the same
    // chunks). The next row's populations through its own links (a face row at odd time), as its
    // sampling reads them.
    const std::ptrdiff_t* next_off = nullptr;
    if (y + 1 < ny) {
      if (interior(y + 1))
        next_off = slot;
      else if (links)
        next_off = (&links_[row_links(y + 1, z)])[1].read;
    }
    const std::size_t next = row + nx_;
    auto fetch_next = [&](std::size_t c0) __attribute__((always_inline)) {
      std::uint64_t mn;
      std::memcpy(&mn, mask + next + c0, 8);
      if (!(mn & any))
        return;
      const std::ptrdiff_t idx = std::ptrdiff_t(next + c0);
      for (int i = 0; i < Q; ++i) {
        __builtin_prefetch(element_address(fd, idx + next_off[i]), 0);
        __builtin_prefetch(element_address(fd, idx + next_off[i] + 7), 0);
      }
      if (force && !const_force)
        for (int a = 0; a < 3; ++a) {
          __builtin_prefetch(element_address(force_[a].data(), idx), 0);
          __builtin_prefetch(element_address(force_[a].data(), idx + 7), 0);
        }
    };
    // The chunks start on the cache lines of the cell arrays where the row allows (speed only): a
    // chunk on a line reads one line of each velocity, force and unshifted population array,
    // against two where it straddles one (at odd time 29 + 6 lines a chunk on a line against 33 +
    // 12 from x = 1 of a row that starts on one; up to 50 at either time from the start of a row
    // off a line, as most are where nx is not a multiple of 8). So the starts after the first are
    // multiples of 8 cells in memory; a first chunk before them overlaps the next (its cells
    // computed twice, to the same values), computed only where it holds sampled cells.
    const std::size_t row_phase = row % 8;
    for (std::size_t x0 = lo_all; x0 < hi_all; x0 += 8 - (row_phase + x0) % 8) {
      const std::size_t c0 = std::min(x0, hi_all - 8);
      std::uint64_t mb;
      std::memcpy(&mb, mask + row + c0, 8);
      if (!(mb & any))
        continue;
      if (next_off)
        fetch_next(c0);
      if (const_force)
        body ? chunk_with.template operator()<true, true>(row + c0, mask + row + c0, body)
             : chunk_with.template operator()<true, false>(row + c0, mask + row + c0, nullptr);
      else
        body ? chunk_with.template operator()<false, true>(row + c0, mask + row + c0, body)
             : chunk_with.template operator()<false, false>(row + c0, mask + row + c0, nullptr);
    }
    if (!even)
      for (const std::size_t c : {std::size_t(0), nx_ - 1})
        if (mask[row + c] & bits)
          face(c);
    return;
  }
  std::size_t x = 0;
  while (x < nx_) {
    if (!(mask[row + x] & bits)) {
      ++x;
      continue;
    }
    std::size_t x1 = x;
    while (x1 < nx_ && (mask[row + x1] & bits))
      ++x1;
    if (!interior_row && !links) {
      for (; x < x1; ++x)
        cell(row + x);
      continue;
    }
    // At odd time the first and last cells of the row are on x faces, and a row on a y or z face
    // has face links throughout.
    const std::size_t lo = even ? x : std::max<std::size_t>(x, 1);
    const std::size_t hi = even ? x1 : std::min(x1, nx_ - 1);
    for (std::size_t c = x; c < lo; ++c)
      face(c);
    if (lo < hi)
      span(row + lo, hi - lo, interior_row ? nullptr : &links[1]);
    for (std::size_t c = std::max(hi, lo); c < x1; ++c)
      face(c);
    x = x1;
  }
}

namespace {
// Sums over z-planes: each plane is summed by one thread, planes are added in order, so the
// result does not depend on the thread count.
template <class Fn>
double ordered_plane_sum(int nz, Fn&& plane) {
  std::vector<double> partial(std::size_t(nz), 0.0);
#pragma omp parallel for schedule(static)
  for (int z = 0; z < nz; ++z)
    partial[std::size_t(z)] = plane(z);
  double s = 0.0;
  for (double v : partial)
    s += v;
  return s;
}
} // namespace

template <class Real>
double Lattice<Real>::total_mass() const {
  return ordered_plane_sum(cfg_.size[2], [&](int z) {
    double s = 0.0;
    for (int i = 0; i < Q; ++i)
      for (int y = 0; y < cfg_.size[1]; ++y) {
        const std::size_t row = i * stride_ + index(0, y, z);
        for (std::size_t x = 0; x < nx_; ++x)
          s += double(f_[row + x]);
      }
    return s;
  });
}

template <class Real>
double Lattice<Real>::kinetic_energy() const {
  return ordered_plane_sum(cfg_.size[2], [&](int z) {
    double s = 0.0;
    for (int y = 0; y < cfg_.size[1]; ++y)
      for (int x = 0; x < cfg_.size[0]; ++x) {
        const auto m = macroscopic(index(x, y, z));
        s += 0.5 * double(m.rho) *
             (double(m.u[0]) * m.u[0] + double(m.u[1]) * m.u[1] + double(m.u[2]) * m.u[2]);
      }
    return s;
  });
}

template <class Real>
std::array<double, 3> Lattice<Real>::total_momentum() const {
  std::array<double, 3> j{};
  for (int a = 0; a < 3; ++a)
    j[a] = ordered_plane_sum(cfg_.size[2], [&](int z) {
      double s = 0.0;
      for (int y = 0; y < cfg_.size[1]; ++y)
        for (int x = 0; x < cfg_.size[0]; ++x) {
          const auto m = macroscopic(index(x, y, z));
          s += double(m.rho) * double(m.u[a]);
        }
      return s;
    });
  return j;
}

template <class Real>
std::size_t Lattice<Real>::memory_bytes() const {
  std::size_t b = f_.size() * sizeof(Real);
  for (int a = 0; a < 3; ++a)
    b += (velocity_[a].size() + force_[a].size()) * sizeof(Real);
  return b;
}

template <class Real>
double Lattice<Real>::bytes_per_cell(const LatticeConfig& cfg) {
  double b = Q * sizeof(Real);
  if (cfg.with_force)
    b += 3 * sizeof(Real);
  b += 3 * sizeof(Real); // velocity field
  return b;
}

template <class Real>
std::size_t Lattice<Real>::population_stride(std::size_t cells) {
  const std::size_t line = 64 / sizeof(Real);
  return ((cells + line - 1) / line) * line + 192 / sizeof(Real);
}

template class Lattice<float>;
template class Lattice<double>;

} // namespace lbmix::lbm
