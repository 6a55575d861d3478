#include "particles/resistance_functions.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace lbmix::particles {

namespace {

// Summation stops once a term is below this fraction of the sum (after at least kMinTerms terms):
// round-off level, the terms decaying geometrically as exp(-2 n alpha).
constexpr double kRelTerm = 1e-17;
constexpr int kMinTerms = 10;
constexpr int kMaxTerms = 2'000'000;

// Brenner's two series share the prefactor and weights; `bracket` is the n-th square bracket.
// Solves m x = rhs for two right-hand sides by Gaussian elimination with partial pivoting (the 4x4
// systems of the bispherical series; written out rather than through Eigen's LU, whose AVX-512 GEMM
// kernels trip GCC 12's -Wmaybe-uninitialized).
using Mat4 = std::array<std::array<double, 4>, 4>;
using Rhs2 = std::array<std::array<double, 2>, 4>;
Rhs2 solve4(Mat4 m, Rhs2 b) {
  for (int k = 0; k < 4; ++k) {
    int piv = k;
    for (int i = k + 1; i < 4; ++i)
      if (std::abs(m[i][k]) > std::abs(m[piv][k]))
        piv = i;
    std::swap(m[k], m[piv]);
    std::swap(b[k], b[piv]);
    for (int i = k + 1; i < 4; ++i) {
      const double f = m[i][k] / m[k][k];
      for (int j = k; j < 4; ++j)
        m[i][j] -= f * m[k][j];
      for (int c = 0; c < 2; ++c)
        b[i][c] -= f * b[k][c];
    }
  }
  for (int k = 3; k >= 0; --k)
    for (int c = 0; c < 2; ++c) {
      double v = b[k][c];
      for (int j = k + 1; j < 4; ++j)
        v -= m[k][j] * b[j][c];
      b[k][c] = v / m[k][k];
    }
  return b;
}

template <class Bracket>
double brenner_series(double h_over_a, Bracket bracket, int* terms) {
  if (!(h_over_a > 1.0) || !std::isfinite(h_over_a))
    throw std::invalid_argument("Brenner series: need h/a > 1 (a gap > 0)");
  const double alpha = std::acosh(h_over_a);
  double sum = 0.0;
  for (int n = 1; n <= kMaxTerms; ++n) {
    const double w = double(n) * (n + 1) / ((2.0 * n - 1) * (2.0 * n + 3));
    const double term = w * (bracket(double(n), alpha) - 1.0);
    sum += term;
    if (n >= kMinTerms && std::abs(term) < kRelTerm * std::abs(sum)) {
      if (terms)
        *terms = n;
      return 4.0 / 3.0 * std::sinh(alpha) * sum;
    }
  }
  throw std::runtime_error("Brenner series did not converge");
}

} // namespace

double brenner_wall_lambda(double h_over_a, int* terms) {
  return brenner_series(
      h_over_a,
      [](double n, double al) {
        const double sa = std::sinh(al), sh = std::sinh((n + 0.5) * al);
        return (2.0 * std::sinh((2 * n + 1) * al) + (2 * n + 1) * std::sinh(2 * al)) /
               (4.0 * sh * sh - (2 * n + 1) * (2 * n + 1) * sa * sa);
      },
      terms);
}

double brenner_free_surface_lambda(double h_over_a, int* terms) {
  return brenner_series(
      h_over_a,
      [](double n, double al) {
        const double sa = std::sinh(al), ch = std::cosh((n + 0.5) * al);
        return (4.0 * ch * ch + (2 * n + 1) * (2 * n + 1) * sa * sa) /
               (2.0 * std::sinh((2 * n + 1) * al) - (2 * n + 1) * std::sinh(2 * al));
      },
      terms);
}

TwoSphereResistance two_sphere_resistance(double a1, double a2, double s) {
  if (!(a1 > 0.0) || !(a2 > 0.0) || !(s > 0.0) || !std::isfinite(a1 + a2 + s))
    throw std::invalid_argument("two_sphere_resistance: need radii > 0 and a gap > 0");
  if (!(a2 / a1 >= 1e-3 && a2 / a1 <= 1e3))
    throw std::invalid_argument("two_sphere_resistance: radius ratio outside [1e-3, 1e3]");
  // Bispherical coordinates: sphere 1 at xi = alpha > 0, sphere 2 at xi = -beta, focal distance c.
  // cosh(alpha) - 1 = ((d - a1)^2 - a2^2)/(2 d a1) = s (s + 2 a2)/(2 d a1), free of cancellation.
  const double d = a1 + a2 + s;
  const double alpha = std::acosh(1.0 + s * (s + 2 * a2) / (2 * d * a1));
  const double beta = std::acosh(1.0 + s * (s + 2 * a1) / (2 * d * a2));
  const double c = a1 * std::sinh(alpha);
  // Per order n: U_n(xi) = A cosh(p xi) + B sinh(p xi) + C cosh(q xi) + D sinh(q xi), p = n - 1/2,
  // q = n + 3/2, written as a e^{p(xi - alpha)} + b e^{-p(xi + beta)} + c' e^{q(xi - alpha)}
  // + d' e^{-q(xi + beta)}, whose exponentials are at most 1 in the fluid: the hyperbolic form loses
  // A - B to round-off once p alpha > ~18. No slip: U_n and dU_n/dxi equal those of the rigid
  // translation, V k_n E(|xi|) with k_n = n(n+1)/sqrt(2) (the expansion of
  // (1 - mu^2)(cosh xi - mu)^{-1/2}, Stimson & Jeffery), E(x) = e^{-px}/(2n-1) - e^{-qx}/(2n+3).
  // Force on sphere 1: (2 sqrt(2) pi mu / c) sum (A + B + C + D), on sphere 2: ... (A - B + C - D),
  // with A + B = 2 a e^{-p alpha}, A - B = 2 b e^{-p beta}, C + D = 2 c' e^{-q alpha},
  // C - D = 2 d' e^{-q beta}; k_n without the factor c^2 of the boundary data, restored below.
  TwoSphereResistance r;
  double sum[2][2] = {{0, 0}, {0, 0}};
  const double smallest = std::min(alpha, beta);
  for (int n = 1; n <= kMaxTerms; ++n) {
    const double p = n - 0.5, q = n + 1.5, k = double(n) * (n + 1) / std::sqrt(2.0);
    const double ep = std::exp(-p * (alpha + beta)), eq = std::exp(-q * (alpha + beta));
    const Mat4 m = {
        {{1.0, ep, 1.0, eq}, {p, -p * ep, q, -q * eq}, {ep, 1.0, eq, 1.0}, {p * ep, -p, q * eq, -q}}};
    auto e = [&](double x) { return std::exp(-p * x) / (2 * n - 1) - std::exp(-q * x) / (2 * n + 3); };
    auto de = [&](double x) {
      return -p * std::exp(-p * x) / (2 * n - 1) + q * std::exp(-q * x) / (2 * n + 3);
    };
    // Columns: (V1, V2) = (1, 0) and (0, 1).
    const Rhs2 x =
        solve4(m, {{{k * e(alpha), 0.0}, {k * de(alpha), 0.0}, {0.0, k * e(beta)}, {0.0, -k * de(beta)}}});
    double biggest = 0.0;
    for (int col = 0; col < 2; ++col) {
      const double t1 = 2.0 * (x[0][col] * std::exp(-p * alpha) + x[2][col] * std::exp(-q * alpha));
      const double t2 = 2.0 * (x[1][col] * std::exp(-p * beta) + x[3][col] * std::exp(-q * beta));
      sum[0][col] += t1;
      sum[1][col] += t2;
      biggest =
          std::max({biggest, std::abs(t1) / std::abs(sum[0][col]), std::abs(t2) / std::abs(sum[1][col])});
    }
    // The terms fall off as exp(-2 n min(alpha, beta)); stop at round-off, but not before the
    // slowest-decaying contributions have started to fall (n alpha_min > 1).
    if (n >= kMinTerms && n * smallest > 1.0 && biggest < kRelTerm) {
      r.terms = n;
      const double f = 2.0 * std::sqrt(2.0) * c / 6.0; // (2 sqrt2 pi mu/c) c^2 / (6 pi mu)
      r.r11 = f * sum[0][0];
      r.r12 = f * sum[0][1];
      r.r21 = f * sum[1][0];
      r.r22 = f * sum[1][1];
      return r;
    }
  }
  throw std::runtime_error("two_sphere_resistance: series did not converge");
}

double squeeze_lambda(double a1, double a2, double s) {
  if (std::isinf(a1))
    std::swap(a1, a2);
  if (std::isinf(a1))
    throw std::invalid_argument("squeeze_lambda: at most one wall");
  if (std::isinf(a2))
    return brenner_wall_lambda(1.0 + s / a1);
  const auto r = two_sphere_resistance(a1, a2, s);
  // G = R^{-1}; 1/(G11 + G22 - 2 G12) = det R / (R11 + R22 + R12 + R21) (R symmetric up to
  // round-off: Lorentz reciprocity).
  const double det = r.r11 * r.r22 - r.r12 * r.r21;
  const double c = det / (r.r11 + r.r22 + r.r12 + r.r21);
  return c / (a1 * a2 / (a1 + a2));
}

double squeeze_log_coefficient(double a1, double a2) {
  if (std::isinf(a1) || std::isinf(a2))
    return 0.2;
  const double b = a2 / a1;
  return (1 + 7 * b + b * b) / (5 * (1 + b) * (1 + b));
}

} // namespace lbmix::particles
