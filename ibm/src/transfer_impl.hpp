#pragma once
// Kernel-templated interpolation and spreading loops, shared by transfer.cpp and
// direct_forcing.cpp (private to the library). The kernel is a template parameter so that the
// inner loops have fixed trip counts and no dispatch per marker.
#include "ibm/grid_view.hpp"
#include "ibm/kernel.hpp"
#include "ibm/markers.hpp"
#include "ibm/transfer.hpp"

#include <cstddef>

namespace lbmix::ibm::detail {

template <Kernel K>
struct Stencil3 {
  AxisStencil x, y, z;
};

template <Kernel K, class Real>
inline Stencil3<K> stencil_of(const GridView<Real>& g, double inv_h, double px, double py, double pz) {
  return {axis_stencil<K>(px * inv_h, g.n[0], g.periodic[0]),
          axis_stencil<K>(py * inv_h, g.n[1], g.periodic[1]),
          axis_stencil<K>(pz * inv_h, g.n[2], g.periodic[2])};
}

// U_l = Σ w u for every marker. Reads g.u, m.position; writes m.u_interp.
template <Kernel K, class Real>
void interpolate_k(const GridView<Real>& g, MarkerSet& m,
                   std::ptrdiff_t min_parallel = parallel_min_markers) {
  constexpr int W = KernelTraits<K>::width;
  const double inv_h = 1.0 / g.spacing;
  const std::size_t nx = static_cast<std::size_t>(g.n[0]);
  const std::size_t nxy = nx * static_cast<std::size_t>(g.n[1]);
  const Real* ux = g.u[0];
  const Real* uy = g.u[1];
  const Real* uz = g.u[2];
  const auto count = static_cast<std::ptrdiff_t>(m.size());
#pragma omp parallel for schedule(static) if (count > min_parallel)
  for (std::ptrdiff_t l = 0; l < count; ++l) {
    const Stencil3<K> s = stencil_of<K>(g, inv_h, m.position[0][l], m.position[1][l], m.position[2][l]);
    double ax = 0.0, ay = 0.0, az = 0.0;
    for (int kz = 0; kz < W; ++kz) {
      const std::size_t oz = static_cast<std::size_t>(s.z.node[kz]) * nxy;
      for (int ky = 0; ky < W; ++ky) {
        const std::size_t oy = oz + static_cast<std::size_t>(s.y.node[ky]) * nx;
        const double wyz = s.z.w[kz] * s.y.w[ky];
        for (int kx = 0; kx < W; ++kx) {
          const std::size_t i = oy + static_cast<std::size_t>(s.x.node[kx]);
          const double w = wyz * s.x.w[kx];
          ax += w * static_cast<double>(ux[i]);
          ay += w * static_cast<double>(uy[i]);
          az += w * static_cast<double>(uz[i]);
        }
      }
    }
    m.u_interp[0][l] = ax;
    m.u_interp[1][l] = ay;
    m.u_interp[2][l] = az;
  }
}

// Adds c = w F_l A_l/h² · force_scale to g.force and velocity_scale·c to g.u (if nonzero) for every
// marker, in the colour/brick order of the plan (see transfer.hpp). `source(l)` gives F_l.
template <Kernel K, class Real, class Source>
void spread_k(const GridView<Real>& g, const SpreadPlan& plan, const MarkerSet& m, Source source,
              double force_scale, double velocity_scale, std::ptrdiff_t min_parallel = parallel_min_markers) {
  constexpr int W = KernelTraits<K>::width;
  const double inv_h = 1.0 / g.spacing;
  const double area_to_volume = force_scale * inv_h * inv_h; // times A_l: ΔV_l/h³ = A_l/h²
  const std::size_t nx = static_cast<std::size_t>(g.n[0]);
  const std::size_t nxy = nx * static_cast<std::size_t>(g.n[1]);
  Real* fx = g.force[0];
  Real* fy = g.force[1];
  Real* fz = g.force[2];
  Real* ux = g.u[0];
  Real* uy = g.u[1];
  Real* uz = g.u[2];
  const bool correct = velocity_scale != 0.0;
#pragma omp parallel if (static_cast <std::ptrdiff_t>(m.size()) > min_parallel)
  for (int c = 0; c < SpreadPlan::num_colours; ++c) {
    const auto bricks = plan.bricks_of_colour(c);
    const auto nb = static_cast<std::ptrdiff_t>(bricks.size());
    // Bricks of one colour touch disjoint nodes: no races. The implicit barrier at the end of
    // `omp for` orders the colours.
#pragma omp for schedule(dynamic, 1)
    for (std::ptrdiff_t bi = 0; bi < nb; ++bi) {
      for (const std::uint32_t l : plan.markers_of_brick(bricks[bi])) {
        const Vec3 F = source(l);
        const double scale = m.area[l] * area_to_volume;
        const double gx = F[0] * scale, gy = F[1] * scale, gz = F[2] * scale;
        const Stencil3<K> s = stencil_of<K>(g, inv_h, m.position[0][l], m.position[1][l], m.position[2][l]);
        for (int kz = 0; kz < W; ++kz) {
          const std::size_t oz = static_cast<std::size_t>(s.z.node[kz]) * nxy;
          for (int ky = 0; ky < W; ++ky) {
            const std::size_t oy = oz + static_cast<std::size_t>(s.y.node[ky]) * nx;
            const double wyz = s.z.w[kz] * s.y.w[ky];
            for (int kx = 0; kx < W; ++kx) {
              const std::size_t i = oy + static_cast<std::size_t>(s.x.node[kx]);
              const double w = wyz * s.x.w[kx];
              const double cx = w * gx, cy = w * gy, cz = w * gz;
              fx[i] += static_cast<Real>(cx);
              fy[i] += static_cast<Real>(cy);
              fz[i] += static_cast<Real>(cz);
              if (correct) {
                ux[i] += static_cast<Real>(velocity_scale * cx);
                uy[i] += static_cast<Real>(velocity_scale * cy);
                uz[i] += static_cast<Real>(velocity_scale * cz);
              }
            }
          }
        }
      }
    }
  }
}

// Runs f.template operator()<K>() for the runtime kernel k.
template <class F>
decltype(auto) with_kernel(Kernel k, F&& f) {
  switch (k) {
  case Kernel::Linear2:
    return f.template operator()<Kernel::Linear2>();
  case Kernel::Roma3:
    return f.template operator()<Kernel::Roma3>();
  case Kernel::Peskin4:
    return f.template operator()<Kernel::Peskin4>();
  case Kernel::Cosine4:
    break;
  }
  return f.template operator()<Kernel::Cosine4>();
}

} // namespace lbmix::ibm::detail
