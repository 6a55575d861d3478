// Decaying 2-D Taylor-Green vortex (reference/validation.md section 7): kinetic energy decays as
// exp(-4 nu k^2 t) with k = 2 pi / L.
#include "lbm/lattice.hpp"

#include <cmath>
#include <gtest/gtest.h>

using namespace lbmix::lbm;

namespace {

template <class Real>
void init_taylor_green(Lattice<Real>& lat, double u0) {
  const int L = lat.size()[0];
  const double k = 2.0 * M_PI / L;
  lat.initialise([&](int x, int y, int) {
    // Pressure p = -(rho u0^2/4)(cos 2kx + cos 2ky), density rho = 1 + 3 p.
    const double p = -0.25 * u0 * u0 * (std::cos(2 * k * x) + std::cos(2 * k * y));
    return Macroscopic<Real>{Real(1.0 + 3.0 * p),
                             {Real(-u0 * std::cos(k * x) * std::sin(k * y)),
                              Real(u0 * std::sin(k * x) * std::cos(k * y)), Real(0)}};
  });
}

double measured_decay_rate(CollisionKind kind, double tau, int L) {
  LatticeConfig cfg;
  cfg.size = {L, L, 1};
  cfg.collision.kind = kind;
  cfg.collision.tau = tau;
  cfg.with_force = false;
  Lattice<double> lat(cfg);
  init_taylor_green(lat, 0.02);
  // Skip the initial acoustic transient of starting from equilibrium, then fit between two times.
  const int t1 = 200, t2 = 1200;
  for (int s = 0; s < t1; ++s)
    lat.step();
  const double e1 = lat.kinetic_energy();
  for (int s = t1; s < t2; ++s)
    lat.step();
  const double e2 = lat.kinetic_energy();
  return std::log(e1 / e2) / (t2 - t1);
}

} // namespace

// 1 % is the tolerance; at 64 nodes per wavelength the scheme's O(k^2 dx^2) dispersion
// error is ~0.1 %, so this fails for any viscosity or forcing-term mistake.
TEST(TaylorGreen, DecayRateWithinOnePercent) {
  for (auto kind : {CollisionKind::BGK, CollisionKind::TRT, CollisionKind::MRT}) {
    const int L = 64;
    const double tau = 0.6, nu = viscosity_from_tau(tau), k = 2 * M_PI / L;
    const double exact = 4 * nu * k * k;
    const double rate = measured_decay_rate(kind, tau, L);
    std::printf("Taylor-Green %s: decay rate %.6e, exact %.6e, relative error %.2e\n",
                std::string(to_string(kind)).c_str(), rate, exact, rate / exact - 1);
    EXPECT_NEAR(rate / exact, 1.0, 0.01) << to_string(kind);
  }
}

// Float and double agree to float accuracy: after 400 steps of a u0 = 0.05 vortex the velocity
// difference stays at the level of float round-off of the populations (~6e-8 of rho = 1 per
// operation, accumulating over steps), far below the 1e-3 relative difference a precision bug
// (a double constant truncated, an int division) would give.
TEST(TaylorGreen, FloatAgreesWithDouble) {
  LatticeConfig cfg;
  cfg.size = {32, 32, 4};
  cfg.collision.tau = 0.6;
  Lattice<double> d(cfg);
  Lattice<float> f(cfg);
  init_taylor_green(d, 0.05);
  init_taylor_green(f, 0.05);
  for (int s = 0; s < 400; ++s) {
    d.step();
    f.step();
  }
  double emax = 0, umax = 0;
  for (std::size_t c = 0; c < d.cells(); ++c) {
    const auto md = d.macroscopic(c);
    const auto mf = f.macroscopic(c);
    for (int a = 0; a < 3; ++a) {
      emax = std::max(emax, std::abs(double(mf.u[a]) - md.u[a]));
      umax = std::max(umax, std::abs(md.u[a]));
    }
  }
  std::printf("float vs double: max velocity difference %.3e of max velocity %.3e\n", emax, umax);
  EXPECT_LT(emax / umax, 1e-4);
}
