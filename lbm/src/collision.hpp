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

// The density and momentum sums rho = sum f_i, j = sum c_i f_i over the 19 populations, from the
// sums and differences of the opposite pairs (i, i + 1) for odd i (c_{i+1} = -c_i):
//   s_p = f_i + f_{i+1},  d_p = f_i - f_{i+1}  (p = (i - 1)/2 = 0..8),
//   rho = f_0 + s_0 + ... + s_8,  j_a = the sum of c_{i,a} d_p over the 5 pairs with c_{i,a} != 0,
// in pair order, without the multiplications by zero (add_scaled): 21 additions after the pairs'
// 18, where the populations one by one take 46, and the TRT collision reuses s and d. Population i
// is f(i), so that a caller can read the populations where they lie (a temporary array of them
// keeps a vector loop scalar). Real may also be a GCC vector of several cells' values (the sums
// lane by lane). The u* sampling (lattice.cpp) sums with the same function, so its velocity is the
// one the collision computes, to the bit.
inline constexpr int kPairs = (Q - 1) / 2;

template <class Real>
LBMIX_KERNEL_INLINE void moments_of_pairs(Real f0, const Real (&s)[kPairs], const Real (&d)[kPairs],
                                          Real& rho, Real& jx, Real& jy, Real& jz) {
  rho = f0;
  jx = jy = jz = Real{};
#pragma GCC unroll 9
  for (int p = 0; p < kPairs; ++p) {
    const int i = 2 * p + 1;
    rho += s[p];
    add_scaled(d3q19::c[i][0], jx, d[p]);
    add_scaled(d3q19::c[i][1], jy, d[p]);
    add_scaled(d3q19::c[i][2], jz, d[p]);
  }
}

// The pairs' sums s_p = f_i + f_{i+1} and differences d_p = f_i - f_{i+1}, i = 2p + 1.
template <class Real, class Get>
LBMIX_KERNEL_INLINE void pair_sums_of(Get&& f, Real (&s)[kPairs], Real (&d)[kPairs]) {
#pragma GCC unroll 9
  for (int p = 0; p < kPairs; ++p) {
    const Real a = f(2 * p + 1), b = f(2 * p + 2);
    s[p] = a + b;
    d[p] = a - b;
  }
}

template <class Real, class Get>
LBMIX_KERNEL_INLINE void moment_sums_of(Get&& f, Real& rho, Real& jx, Real& jy, Real& jz) {
  Real s[kPairs], d[kPairs];
  pair_sums_of<Real>(f, s, d);
  moments_of_pairs(f(0), s, d, rho, jx, jy, jz);
}

// The velocity with the half-force shift, u = (j + F/2)/rho.
template <class Real>
LBMIX_KERNEL_INLINE void shifted_velocity(Real rho, Real jx, Real jy, Real jz, Real Fx, Real Fy, Real Fz,
                                          Real& ux, Real& uy, Real& uz) {
  const Real inv = Real(1) / rho;
  ux = (jx + Real(0.5) * Fx) * inv;
  uy = (jy + Real(0.5) * Fy) * inv;
  uz = (jz + Real(0.5) * Fz) * inv;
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
  shifted_velocity(rho, jx, jy, jz, Fx, Fy, Fz, ux, uy, uz);
}

// TRT (Ginzburg 2008) with Guo forcing split into its even and odd parts; BGK is the special case
// omega_minus == omega_plus. Per opposite pair (i, j) of weight w, with cu = c_i.u, cF = c_i.F and
// the pair's sum s = f_i + f_j and difference d = f_i - f_j (moment_sums_of's), the post-collision
// pair is f_i = e + o, f_j = e - o with its even and odd parts
//   e = s/2 - w+ (s/2 - w rho (1 + 4.5 cu^2 - 1.5 u^2)) + (1 - w+/2) w (9 cu cF - 3 u.F),
//   o = d/2 - w- (d/2 - 3 w rho cu) + (1 - w-/2) 3 w cF,
// collected into per-cell coefficients of their terms in cu, cF, s and d, the same for every pair
// of a weight (1/18 for the faces' pairs, 1/36 for the edges'):
//   e = E_w + cu (P_w cu + Q_w cF) + (1 - w+)/2 s,  E_w = w (w+ rho (1 - 1.5 u^2) - 3 (1 - w+/2) u.F),
//   o = R_w cu + S_w cF + (1 - w-)/2 d,             P_w = 4.5 w+ w rho,  Q_w = 9 (1 - w+/2) w,
//                                                   R_w = 3 w- w rho,    S_w = 3 (1 - w-/2) w,
// and the rest population f_0 + w+ (w_0 rho (1 - 1.5 u^2) - f_0) - 3 (1 - w+/2) w_0 u.F =
// (1 - w+) f_0 + w_0 x with x = w+ rho (1 - 1.5 u^2) - 3 (1 - w+/2) u.F (so E_w = w x). The same
// operator in about 12 operations a pair with a force and 10 without (the pair's sum and difference
// included), where the form above, f_i and f_j relaxed towards their equilibria, takes about 26 and
// 19; and the populations are not needed once summed (18 values fewer live across the kernel, which
// spilled registers). The step with a force field was not bound by memory there: this form took 8 % off it on
// 2 threads and 11 % on 1 (152^3, double; 7 % off the step without a force on 1 thread, and nothing on 2,
// which is bound by memory). Its values differ from the form above by round-off.
struct Trt {
  template <class Real, bool Force>
  static LBMIX_KERNEL_INLINE void collide(Real (&f)[Q], Real Fx, Real Fy, Real Fz,
                                          const CollisionParams<Real>& p, Real& rho, Real& ux, Real& uy,
                                          Real& uz) {
    Real s[kPairs], d[kPairs];
    pair_sums_of<Real>(
        [&](int i) __attribute__((always_inline)) { return f[i]; }, s, d);
    Real jx, jy, jz;
    moments_of_pairs(f[0], s, d, rho, jx, jy, jz);
    shifted_velocity(rho, jx, jy, jz, Fx, Fy, Fz, ux, uy, uz);
    const Real wp = p.omega_plus, wm = p.omega_minus;
    const Real usq15 = Real(1.5) * (ux * ux + uy * uy + uz * uz);
    const Real fp = Real(1) - Real(0.5) * wp, fm = Real(1) - Real(0.5) * wm;
    const Real cp = Real(0.5) * (Real(1) - wp), cm = Real(0.5) * (Real(1) - wm);
    Real x = wp * (rho - rho * usq15);
    if constexpr (Force)
      x -= Real(3) * fp * (ux * Fx + uy * Fy + uz * Fz);
    f[0] = (Real(1) - wp) * f[0] + Real(d3q19::w[0]) * x;
    static_assert(d3q19::w[1] == d3q19::w[6] && d3q19::w[7] == d3q19::w[18] && d3q19::w[6] != d3q19::w[7]);
    Real E[2], P[2], R[2], Qw[2], S[2]; // per weight: [0] the faces' pairs (1-6), [1] the edges' (7-18)
    for (int k = 0; k < 2; ++k) {
      const Real w = Real(d3q19::w[k == 0 ? 1 : 7]);
      E[k] = w * x;
      P[k] = (Real(4.5) * w * wp) * rho;
      R[k] = (Real(3) * w * wm) * rho;
      Qw[k] = Real(9) * w * fp;
      S[k] = Real(3) * w * fm;
    }
#pragma GCC unroll 9
    for (int k = 0; k < kPairs; ++k) {
      const int i = 2 * k + 1, j = i + 1; // c_j = -c_i
      const int g = i < 7 ? 0 : 1;
      const Real cu = cdot(i, ux, uy, uz);
      Real t = P[g] * cu;
      Real o = R[g] * cu;
      if constexpr (Force) {
        const Real cF = cdot(i, Fx, Fy, Fz);
        t += Qw[g] * cF;
        o += S[g] * cF;
      }
      const Real e = E[g] + cu * t + cp * s[k];
      o += cm * d[k];
      f[i] = e + o;
      f[j] = e - o;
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
