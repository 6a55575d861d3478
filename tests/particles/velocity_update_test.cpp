// The three velocity updates of resolved spheres against their closed forms.
#include "particles/velocity_update.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
struct OneSphere {
  lp::SphereSet s;
  lp::PreviousVelocities prev;
  std::vector<Vector3d> f{Vector3d(0.3, -0.2, 0.1), Vector3d::Zero()};
  std::vector<Vector3d> t{Vector3d(0.0, 0.0, 0.5), Vector3d::Zero()};
  std::vector<Vector3d> zero{Vector3d::Zero(), Vector3d::Zero()};
  double rho_p = 1.5, a = 2.0;
  double mp() const { return rho_p * lp::sphere_volume(a); }
  double mf() const { return lp::sphere_volume(a); }
  double ip() const { return 0.4 * mp() * a * a; }
  OneSphere() {
    s.add(Vector3d::Zero(), a, rho_p);
    s.add(Vector3d(9, 0, 0), 1.0, 2.0, 0, Vector3d(0.1, 0, 0), Vector3d::Zero(), false); // driven
    prev.reset(s);
  }
};
const Vector3d kG(0.0, 0.0, -1e-3);
} // namespace

TEST(VelocityUpdate, InternalMomentumUnderConstantForce) {
  // No internal-momentum change (dP = 0): m_p dU/dt = F + (m_p - m_f) g, so U after N steps is
  // N dt (F + (m_p - m_f) g)/m_p; rounding of N additions, 1e-14 relative.
  OneSphere o;
  const int N = 50;
  const double dt = 0.5;
  for (int k = 0; k < N; ++k)
    lp::internal_momentum_update(o.s, dt, 1.0, kG, o.f, o.t, o.zero, o.zero, o.prev);
  const Vector3d want = N * dt * (o.f[0] + (o.mp() - o.mf()) * kG) / o.mp();
  EXPECT_LT((o.s.velocity[0] - want).norm(), 1e-14 * want.norm());
  EXPECT_NEAR(o.s.angular_velocity[0].z(), N * dt * 0.5 / o.ip(), 1e-14 * N * dt * 0.5 / o.ip());
  EXPECT_EQ(o.s.velocity[1], Vector3d(0.1, 0, 0)); // the driven sphere keeps its velocity
  // dP enters as an impulse: dP alone changes U by dP/m_p.
  lp::SphereSet s2 = o.s;
  const std::vector<Vector3d> dp{Vector3d(1.0, 0, 0), Vector3d::Zero()};
  const Vector3d before = s2.velocity[0];
  lp::internal_momentum_update(s2, dt, 1.0, Vector3d::Zero(), o.zero, o.zero, dp, o.zero, o.prev);
  EXPECT_NEAR(s2.velocity[0].x() - before.x(), 1.0 / o.mp(), 1e-15);
}

TEST(VelocityUpdate, SplitDerivativeIsTheGeometricSeries) {
  // From rest under a constant force (no gravity): dU_k = (dt F/m_p) sum_{l<k} r^l, r = rho_f/rho_p,
  // so U_k = (dt F/m_p)/(1 - r) [k - r (1 - r^k)/(1 - r)], and dU_k -> dt F/(m_p - m_f).
  OneSphere o;
  const double dt = 1.0, r = 1.0 / o.rho_p;
  const int K = 40;
  Vector3d last = Vector3d::Zero();
  Vector3d du_last = Vector3d::Zero();
  for (int k = 1; k <= K; ++k) {
    lp::split_derivative_update(o.s, dt, 1.0, Vector3d::Zero(), o.f, o.t, o.prev);
    const double series = (k - r * (1 - std::pow(r, k)) / (1 - r)) / (1 - r);
    const Vector3d want = dt * o.f[0] / o.mp() * series;
    EXPECT_LT((o.s.velocity[0] - want).norm(), 1e-13 * want.norm()) << "step " << k;
    du_last = o.s.velocity[0] - last;
    last = o.s.velocity[0];
  }
  const Vector3d limit = dt * o.f[0] / (o.mp() - o.mf());
  EXPECT_LT((du_last - limit).norm(), 2 * std::pow(r, K) * limit.norm()); // the series' remainder r^K
  // Rotation: the same series with I_f/I_p = r.
  const double wk = (K - r * (1 - std::pow(r, K)) / (1 - r)) / (1 - r) * dt * 0.5 / o.ip();
  EXPECT_NEAR(o.s.angular_velocity[0].z(), wk, 1e-13 * wk);
  EXPECT_EQ(o.s.velocity[1], Vector3d(0.1, 0, 0));
}

TEST(VelocityUpdate, RigidInternalFluidIsTheSeriesLimit) {
  // (m_p - m_f) dU/dt = F + (m_p - m_f) g: each step adds dt F/(m_p - m_f) + dt g, the split
  // derivative's asymptotic increment.
  OneSphere o;
  lp::rigid_internal_fluid_update(o.s, 1.0, 1.0, kG, o.f, o.t, o.prev);
  const Vector3d want = o.f[0] / (o.mp() - o.mf()) + kG;
  EXPECT_LT((o.s.velocity[0] - want).norm(), 1e-15);
  EXPECT_NEAR(o.s.angular_velocity[0].z(), 0.5 / (o.ip() * (1 - 1 / o.rho_p)), 1e-15);
}

TEST(VelocityUpdate, RejectsShortSpans) {
  OneSphere o;
  const std::vector<Vector3d> one(1);
  EXPECT_THROW(lp::split_derivative_update(o.s, 1.0, 1.0, kG, one, o.t, o.prev), std::invalid_argument);
  lp::PreviousVelocities empty;
  EXPECT_THROW(lp::split_derivative_update(o.s, 1.0, 1.0, kG, o.f, o.t, empty), std::invalid_argument);
}
