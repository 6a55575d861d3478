// Plane channel flows between half-way bounce-back walls at y = -1/2 and y = N - 1/2.
#include "lbm/lattice.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <vector>

using namespace lbmix::lbm;

namespace {

LatticeConfig channel(int n, CollisionKind kind, double tau) {
  LatticeConfig cfg;
  cfg.size = {1, n, 1};
  cfg.boundaries.faces[YMinus].type = cfg.boundaries.faces[YPlus].type = FaceType::Wall;
  cfg.collision.kind = kind;
  cfg.collision.tau = tau;
  return cfg;
}

// Runs to steady state: the velocity change per 100 steps below 1e-14 of the maximum, which
// for the slowest decaying mode leaves a residual of order 1e-13 relative.
template <class Real>
std::vector<double> steady_profile(Lattice<Real>& lat) {
  const int n = lat.size()[1];
  std::vector<double> u(n), prev(n, 0.0);
  for (int block = 0; block < 5000; ++block) {
    for (int s = 0; s < 100; ++s)
      lat.step();
    double change = 0, umax = 0;
    for (int y = 0; y < n; ++y) {
      u[y] = lat.macroscopic(lat.index(0, y, 0)).u[0];
      change = std::max(change, std::abs(u[y] - prev[y]));
      umax = std::max(umax, std::abs(u[y]));
    }
    prev = u;
    if (change < 1e-14 * umax)
      break;
  }
  return u;
}

// Force-driven Poiseuille flow, H = N: u(y) = g/(2 nu) (H^2/4 - (y - (N-1)/2)^2)
// (reference/validation.md section 7). Returns the relative L2 error, at fixed tau and fixed
// maximum velocity (diffusive scaling: g ~ 1/N^2).
double poiseuille_error(int n, CollisionKind kind, double tau, double magic = 3.0 / 16.0, double s_q = 0.0,
                        double s_m = 0.0) {
  auto cfg = channel(n, kind, tau);
  cfg.collision.magic = magic;
  cfg.collision.mrt.s_q = s_q;
  cfg.collision.mrt.s_m = s_m;
  Lattice<double> lat(cfg);
  const double nu = viscosity_from_tau(tau), umax = 0.01;
  const double g = 8.0 * nu * umax / (double(n) * n);
  lat.fill_force({g, 0.0, 0.0});
  lat.initialise([](int, int, int) { return Macroscopic<double>{1.0, {0.0, 0.0, 0.0}}; });
  const auto u = steady_profile(lat);
  double e2 = 0, r2 = 0;
  for (int y = 0; y < n; ++y) {
    const double yc = y - 0.5 * (n - 1);
    const double exact = g / (2 * nu) * (0.25 * n * n - yc * yc);
    e2 += (u[y] - exact) * (u[y] - exact);
    r2 += exact * exact;
  }
  return std::sqrt(e2 / r2);
}

double fitted_order(const std::vector<int>& n, const std::vector<double>& err) {
  // Least-squares slope of log(err) against log(1/N).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double m = double(n.size());
  for (std::size_t k = 0; k < n.size(); ++k) {
    const double x = std::log(1.0 / n[k]), y = std::log(err[k]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}

} // namespace

// BGK's bounce-back wall sits at a tau-dependent distance from half-way, an O(dx^2) error at fixed
// tau: the fitted order must be second (1.9 leaves room for the higher-order terms at N = 8).
TEST(Poiseuille, BgkConvergesAtSecondOrder) {
  const std::vector<int> n = {8, 16, 32};
  std::vector<double> err;
  for (int k : n)
    err.push_back(poiseuille_error(k, CollisionKind::BGK, 0.9));
  const double order = fitted_order(n, err);
  RecordProperty("order", std::to_string(order));
  std::printf("BGK tau=0.9 Poiseuille L2 errors %.3e %.3e %.3e, fitted order %.3f\n", err[0], err[1], err[2],
              order);
  EXPECT_GE(order, 1.9);
  EXPECT_LT(err[2], 1e-2);
}

// MRT with d'Humieres' fixed odd rates s_q = 1.2, s_m = 1.98 (not the magic ones) has a
// tau-dependent wall slip: second order.
TEST(Poiseuille, MrtFixedRatesConvergeAtSecondOrder) {
  const std::vector<int> n = {8, 16, 32};
  std::vector<double> err;
  for (int k : n)
    err.push_back(poiseuille_error(k, CollisionKind::MRT, 0.9, 3.0 / 16.0, 1.2, 1.98));
  const double order = fitted_order(n, err);
  std::printf("MRT tau=0.9 Poiseuille L2 errors %.3e %.3e %.3e, fitted order %.3f\n", err[0], err[1], err[2],
              order);
  EXPECT_GE(order, 1.9);
}

// TRT with Lambda = 1/4 (not the magic value) still converges at second order.
TEST(Poiseuille, TrtQuarterConvergesAtSecondOrder) {
  const std::vector<int> n = {8, 16, 32};
  std::vector<double> err;
  for (int k : n)
    err.push_back(poiseuille_error(k, CollisionKind::TRT, 0.9, 0.25));
  const double order = fitted_order(n, err);
  std::printf("TRT L=1/4 tau=0.9 Poiseuille L2 errors %.3e %.3e %.3e, fitted order %.3f\n", err[0], err[1],
              err[2], order);
  EXPECT_GE(order, 1.9);
}

// With Lambda = 3/16 the parabola is an exact solution of TRT with half-way bounce-back
// (Ginzburg 2008), whatever tau and N: only round-off remains. 1e-11 relative allows for the
// accumulated round-off of ~1e5 steps at steady state; any wall offset would give >1e-4.
TEST(Poiseuille, TrtMagicPutsWallExactlyHalfway) {
  for (double tau : {0.55, 0.9, 1.7}) {
    const double err = poiseuille_error(8, CollisionKind::TRT, tau);
    std::printf("TRT L=3/16 tau=%.2f N=8 Poiseuille L2 error %.3e\n", tau, err);
    EXPECT_LT(err, 1e-11) << "tau " << tau;
  }
}

// MRT with its odd rates from the magic parameter (s_q = s_m = 0) removes the O(1) wall slip of the
// fixed-rate MRT (1.7e-2 at N = 8 above); what remains comes from the even ghost moments
// (e, eps, pi) relaxing at their own rates, which TRT ties to the shear rate. Measured 2.4e-6 at
// tau = 0.55 and 4e-8 at 0.9; the bound 1e-5 is 1000 times below the fixed-rate error.
TEST(Poiseuille, MrtMagicOddRatesNearlyHalfway) {
  for (double tau : {0.55, 0.9}) {
    const double err = poiseuille_error(8, CollisionKind::MRT, tau, 3.0 / 16.0, 0.0, 0.0);
    std::printf("MRT odd rates magic tau=%.2f N=8 Poiseuille L2 error %.3e\n", tau, err);
    EXPECT_LT(err, 1e-5) << "tau " << tau;
  }
}

// Couette flow: resting wall at y = -1/2, wall moving with U at y = N - 1/2. The linear profile is
// an exact solution of the scheme with half-way bounce-back for every operator.
TEST(Couette, LinearProfileWithMovingWall) {
  for (auto kind : {CollisionKind::BGK, CollisionKind::TRT, CollisionKind::MRT}) {
    const int n = 12;
    auto cfg = channel(n, kind, 0.8);
    cfg.boundaries.faces[YPlus].velocity = {0.02, 0.0, 0.0};
    Lattice<double> lat(cfg);
    lat.initialise([](int, int, int) { return Macroscopic<double>{1.0, {0.0, 0.0, 0.0}}; });
    const auto u = steady_profile(lat);
    double emax = 0;
    for (int y = 0; y < n; ++y)
      emax = std::max(emax, std::abs(u[y] - 0.02 * (y + 0.5) / n));
    std::printf("Couette %s: max error %.3e of U = 0.02\n", std::string(to_string(kind)).c_str(), emax);
    // BGK and TRT: 1e-13 absolute, the round-off of a steady state of O(0.02) velocities. MRT's
    // even ghost moments relax at their own rates and leave a small residual (measured 5.5e-9,
    // i.e. 3e-7 U): bounded by 1e-6 U.
    EXPECT_LT(emax, kind == CollisionKind::MRT ? 2e-8 : 1e-13) << to_string(kind);
  }
}
