#pragma once
// Collision operators as small inline kernels on one cell's 19 populations. Each kernel
//   reads  f[19] (post-streaming populations) and the cell's force density F,
//   writes f[19] (post-collision populations) and the cell's density and velocity,
// with the velocity u = (sum c f + F/2)/rho of Guo, Zheng & Shi (2002). The kernels are written
// branch-free so that the per-row loop in lattice.cpp vectorises across cells.
#include "lbm/config.hpp"
#include "lbm/d3q19.hpp"

#include <array>

// The kernels below run inside the vectorised per-row loops of lattice.cpp: they must be inlined
// there (a call leaves the loop scalar), and with their loops unrolled they look larger to the
// inliner than they are once the branches on the constant lattice velocities have folded.
#define LBMIX_KERNEL_INLINE inline __attribute__((always_inline))

namespace lbmix::lbm::detail {

using d3q19::Q;

template <class Real>
struct CollisionParams {
  Real omega_plus;       // 1/tau: shear (even) rate
  Real omega_minus;      // odd rate (TRT); equal to omega_plus for BGK
  std::array<Real, Q> s; // MRT rates per moment
};

template <class Real>
CollisionParams<Real> make_params(const CollisionConfig& c);

// The sums below are written for loops that the compiler unrolls fully (#pragma GCC unroll), so
// that the lattice velocity components are constants and the branches on them fold away.

// s += c v for a lattice component c in {-1, 0, 1}: an add, a subtract or nothing. The same value
// as the multiply-add s + c v to the last bit (the product by +-1 is exact, and adding the zero
// product leaves s unchanged up to the sign of a zero s) without its multiplications by zero.
template <class Real>
LBMIX_KERNEL_INLINE void add_scaled(int c, Real& s, Real v) {
  if (c == 1)
    s += v;
  else if (c == -1)
    s -= v;
}

// c_i . (x, y, z) with only the non-zero components of c_i, in x, y, z order: the value of the
// full sum (cx x + cy y) + cz z to the last bit (see add_scaled), in at most one add.
template <class Real>
LBMIX_KERNEL_INLINE Real cdot(int i, Real x, Real y, Real z) {
  const int cx = d3q19::c[i][0], cy = d3q19::c[i][1], cz = d3q19::c[i][2];
  if (cx != 0) {
    Real s = cx == 1 ? x : -x;
    add_scaled(cy, s, y);
    add_scaled(cz, s, z);
    return s;
  }
  if (cy != 0) {
    Real s = cy == 1 ? y : -y;
    add_scaled(cz, s, z);
    return s;
  }
  if (cz != 0)
    return cz == 1 ? z : -z;
  return Real(0);
}

// The density and momentum sums rho = sum f_i, j = sum c_i f_i over the 19 populations in index
// order, without the multiplications by zero (add_scaled); population i is f(i), so that a caller
// can read the populations where they lie (a temporary array of them keeps a vector loop scalar).
// Real may also be a GCC vector of several cells' values (the sums lane by lane).
template <class Real, class Get>
LBMIX_KERNEL_INLINE void moment_sums_of(Get&& f, Real& rho, Real& jx, Real& jy, Real& jz) {
  rho = Real{};
  jx = jy = jz = Real{};
#pragma GCC unroll 19
  for (int i = 0; i < Q; ++i) {
    const Real p = f(i);
    rho += p;
    add_scaled(d3q19::c[i][0], jx, p);
    add_scaled(d3q19::c[i][1], jy, p);
    add_scaled(d3q19::c[i][2], jz, p);
  }
}
template <class Real>
LBMIX_KERNEL_INLINE void moment_sums(const Real (&f)[Q], Real& rho, Real& jx, Real& jy, Real& jz) {
  moment_sums_of<Real>(
      [&](int i) __attribute__((always_inline)) { return f[i]; }, rho, jx, jy, jz);
}

// Zeroth and first moments with the half-force shift.
template <class Real>
LBMIX_KERNEL_INLINE void moments(const Real (&f)[Q], Real Fx, Real Fy, Real Fz, Real& rho, Real& ux, Real& uy,
                                 Real& uz) {
  Real jx, jy, jz;
  moment_sums(f, rho, jx, jy, jz);
  const Real inv = Real(1) / rho;
  ux = (jx + Real(0.5) * Fx) * inv;
  uy = (jy + Real(0.5) * Fy) * inv;
  uz = (jz + Real(0.5) * Fz) * inv;
}

// TRT (Ginzburg 2008) with Guo forcing split into its even and odd parts; BGK is the special case
// omega_minus == omega_plus (identical arithmetic to the single-rate form).
struct Trt {
  template <class Real, bool Force>
  static LBMIX_KERNEL_INLINE void collide(Real (&f)[Q], Real Fx, Real Fy, Real Fz,
                                          const CollisionParams<Real>& p, Real& rho, Real& ux, Real& uy,
                                          Real& uz) {
    moments(f, Fx, Fy, Fz, rho, ux, uy, uz);
    const Real wp = p.omega_plus, wm = p.omega_minus;
    const Real usq15 = Real(1.5) * (ux * ux + uy * uy + uz * uz);
    const Real uF = Force ? ux * Fx + uy * Fy + uz * Fz : Real(0);
    const Real fp = Real(1) - Real(0.5) * wp, fm = Real(1) - Real(0.5) * wm;
    {
      const Real feq = Real(d3q19::w[0]) * rho * (Real(1) - usq15);
      f[0] += -wp * (f[0] - feq) + (Force ? fp * Real(d3q19::w[0]) * Real(-3) * uF : Real(0));
    }
#pragma GCC unroll 9
    for (int i = 1; i < Q; i += 2) {
      const int j = i + 1; // c_j = -c_i
      const Real w = Real(d3q19::w[i]);
      const Real cu = cdot(i, ux, uy, uz);
      const Real eqp = w * rho * (Real(1) + Real(4.5) * cu * cu - usq15);
      const Real eqm = w * rho * Real(3) * cu;
      const Real fpl = Real(0.5) * (f[i] + f[j]);
      const Real fmi = Real(0.5) * (f[i] - f[j]);
      Real even = -wp * (fpl - eqp);
      Real odd = -wm * (fmi - eqm);
      if constexpr (Force) {
        const Real cF = cdot(i, Fx, Fy, Fz);
        even += fp * w * (Real(9) * cu * cF - Real(3) * uF);
        odd += fm * w * Real(3) * cF;
      }
      f[i] += even + odd;
      f[j] += even - odd;
    }
  }
};

// The orthogonal moment basis of d'Humieres et al. (2002, Phil. Trans. R. Soc. A 360:437), rows in
// their order: rho, e, eps, jx, qx, jy, qy, jz, qz, 3pxx, 3pixx, pww, piww, pxy, pyz, pxz, mx, my, mz.
struct MrtBasis {
  std::array<std::array<double, Q>, Q> m{};
  std::array<double, Q> norm2{}; // sum_i M_ki^2, so that M^-1 = M^T diag(1/norm2)
};

constexpr MrtBasis make_mrt_basis() {
  MrtBasis b{};
  for (int i = 0; i < Q; ++i) {
    const double x = d3q19::c[i][0], y = d3q19::c[i][1], z = d3q19::c[i][2];
    const double c2 = x * x + y * y + z * z;
    const double row[Q] = {1.0,
                           19.0 * c2 - 30.0,
                           (21.0 * c2 * c2 - 53.0 * c2 + 24.0) / 2.0,
                           x,
                           (5.0 * c2 - 9.0) * x,
                           y,
                           (5.0 * c2 - 9.0) * y,
                           z,
                           (5.0 * c2 - 9.0) * z,
                           3.0 * x * x - c2,
                           (3.0 * c2 - 5.0) * (3.0 * x * x - c2),
                           y * y - z * z,
                           (3.0 * c2 - 5.0) * (y * y - z * z),
                           x * y,
                           y * z,
                           x * z,
                           (y * y - z * z) * x,
                           (z * z - x * x) * y,
                           (x * x - y * y) * z};
    for (int k = 0; k < Q; ++k)
      b.m[k][i] = row[k];
  }
  for (int k = 0; k < Q; ++k)
    for (int i = 0; i < Q; ++i)
      b.norm2[k] += b.m[k][i] * b.m[k][i];
  return b;
}

inline constexpr MrtBasis mrt_basis = make_mrt_basis();

// MRT with Guo forcing in moment space: m* = m - S(m - m_eq) + (I - S/2) M F_guo, evaluated as
// f* = f - M^-1 [S M (f - f_eq) - (I - S/2) M F_guo]. Conserved moments drop out exactly.
struct Mrt {
  template <class Real, bool Force>
  static LBMIX_KERNEL_INLINE void collide(Real (&f)[Q], Real Fx, Real Fy, Real Fz,
                                          const CollisionParams<Real>& p, Real& rho, Real& ux, Real& uy,
                                          Real& uz) {
    moments(f, Fx, Fy, Fz, rho, ux, uy, uz);
    const Real usq15 = Real(1.5) * (ux * ux + uy * uy + uz * uz);
    const Real uF = Force ? ux * Fx + uy * Fy + uz * Fz : Real(0);
    Real d[Q], src[Q];
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) {
      const Real w = Real(d3q19::w[i]);
      const Real cu = cdot(i, ux, uy, uz);
      d[i] = f[i] - w * rho * (Real(1) + Real(3) * cu + Real(4.5) * cu * cu - usq15);
      if constexpr (Force) {
        const Real cF = cdot(i, Fx, Fy, Fz);
        src[i] = w * (Real(3) * (cF - uF) + Real(9) * cu * cF);
      }
    }
    // The basis products in full: skipping the basis' zero entries moved MRT runs by 1e-16 (the
    // compiler then contracts the remaining products differently), so they stay.
    Real y[Q];
#pragma GCC unroll 19
    for (int k = 0; k < Q; ++k) {
      Real md = 0, ms = 0;
#pragma GCC unroll 19
      for (int i = 0; i < Q; ++i) {
        md += Real(mrt_basis.m[k][i]) * d[i];
        if constexpr (Force)
          ms += Real(mrt_basis.m[k][i]) * src[i];
      }
      y[k] = (p.s[k] * md - (Force ? (Real(1) - Real(0.5) * p.s[k]) * ms : Real(0))) *
             Real(1.0 / mrt_basis.norm2[k]);
    }
#pragma GCC unroll 19
    for (int i = 0; i < Q; ++i) {
      Real back = 0;
#pragma GCC unroll 19
      for (int k = 0; k < Q; ++k)
        back += Real(mrt_basis.m[k][i]) * y[k];
      f[i] -= back;
    }
  }
};

} // namespace lbmix::lbm::detail
