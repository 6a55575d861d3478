// The two-parameter collision model (Yamamoto et al. 2001; validation.md §5) against hand-derived
// closed forms, and its conservation properties on random collisions.
#include "particles/collision_model.hpp"

#include "particles/placement.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
// All checks below compare O(1) numbers computed along two different routes; 1e-13 allows the
// dozen or so roundings of each route.
constexpr double kTol = 1e-13;

void expect_vec(const Vector3d& a, const Vector3d& b, double tol = kTol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
  EXPECT_NEAR(a.z(), b.z(), tol);
}
} // namespace

TEST(CollisionModel, HeadOnUnequalMassesMatchesOneDimensionalRestitution) {
  // 1-D: v1' = (m1 v1 + m2 v2 - m2 e (v1 - v2))/(m1 + m2), v2' = (m1 v1 + m2 v2 + m1 e (v1 - v2))/(m1 + m2).
  const double m1 = 2.0, m2 = 5.0, e = 0.7, u1 = 1.3, u2 = -0.4;
  Vector3d v1(0, 0, u1), w1 = Vector3d::Zero(), v2(0, 0, u2), w2 = Vector3d::Zero();
  const auto out = lp::collide({e, 0.3}, Vector3d::UnitZ(), {v1, w1, 1.0, 1.0 / m1}, {v2, w2, 2.0, 1.0 / m2});
  EXPECT_EQ(out, lp::ContactOutcome::Sticking); // no slip at all: the sticking branch with G_t = 0
  EXPECT_NEAR(v1.z(), (m1 * u1 + m2 * u2 - m2 * e * (u1 - u2)) / (m1 + m2), kTol);
  EXPECT_NEAR(v2.z(), (m1 * u1 + m2 * u2 + m1 * e * (u1 - u2)) / (m1 + m2), kTol);
  expect_vec(w1, Vector3d::Zero());
  expect_vec(w2, Vector3d::Zero());
  EXPECT_NEAR(v2.z() - v1.z(), -e * (u2 - u1), kTol);
}

TEST(CollisionModel, ObliqueEqualSpheresSticking) {
  // Sphere 1 (v = (vt, 0, vn)) hits sphere 2 at rest along n = z; equal masses and radii a.
  // Sticking: v1' = (6/7 vt, 0, (1-e)/2 vn), v2' = (vt/7, 0, (1+e)/2 vn),
  // w1' = w2' = -(5/(14 a)) vt y.
  const double a = 0.8, e = 0.6, mu = 0.4, vn = 1.0, vt = 0.5; // vt/vn = 0.5 < 3.5 mu (1+e) = 2.24
  Vector3d v1(vt, 0, vn), w1 = Vector3d::Zero(), v2 = Vector3d::Zero(), w2 = Vector3d::Zero();
  const auto out = lp::collide({e, mu}, Vector3d::UnitZ(), {v1, w1, a, 1.0}, {v2, w2, a, 1.0});
  ASSERT_EQ(out, lp::ContactOutcome::Sticking);
  expect_vec(v1, Vector3d(6.0 / 7.0 * vt, 0, 0.5 * (1 - e) * vn));
  expect_vec(v2, Vector3d(vt / 7.0, 0, 0.5 * (1 + e) * vn));
  expect_vec(w1, Vector3d(0, -5.0 / (14.0 * a) * vt, 0));
  expect_vec(w2, Vector3d(0, -5.0 / (14.0 * a) * vt, 0));
  // Zero tangential slip at the contact afterwards.
  const Vector3d n = Vector3d::UnitZ();
  const Vector3d G = v1 - v2 + (a * w1 + a * w2).cross(n);
  expect_vec(G - G.dot(n) * n, Vector3d::Zero());
}

TEST(CollisionModel, ObliqueEqualSpheresSliding) {
  // Sliding: v1' = (vt - mu (1+e) vn/2, 0, (1-e)/2 vn), w1' = w2' = -(5/(4 a)) mu (1+e) vn y.
  const double a = 1.1, e = 0.9, mu = 0.1, vn = 1.0, vt = 2.0; // vt/vn = 2 > 3.5 mu (1+e) = 0.665
  Vector3d v1(vt, 0, vn), w1 = Vector3d::Zero(), v2 = Vector3d::Zero(), w2 = Vector3d::Zero();
  const auto out = lp::collide({e, mu}, Vector3d::UnitZ(), {v1, w1, a, 1.0}, {v2, w2, a, 1.0});
  ASSERT_EQ(out, lp::ContactOutcome::Sliding);
  expect_vec(v1, Vector3d(vt - 0.5 * mu * (1 + e) * vn, 0, 0.5 * (1 - e) * vn));
  expect_vec(v2, Vector3d(0.5 * mu * (1 + e) * vn, 0, 0.5 * (1 + e) * vn));
  expect_vec(w1, Vector3d(0, -1.25 / a * mu * (1 + e) * vn, 0));
  expect_vec(w2, Vector3d(0, -1.25 / a * mu * (1 + e) * vn, 0));
}

TEST(CollisionModel, StickSlideSwitchAtTheThresholdAngleIsContinuous) {
  // tan(theta) = |G_t|/(G·n) = (7/2) mu (1+e) separates the branches; at the threshold both give
  // the same result, so just below and just above differ only by O(epsilon).
  const double e = 0.5, mu = 0.2, vn = 1.0, crit = 3.5 * mu * (1 + e);
  const double eps = 1e-9;
  auto run = [&](double vt, Vector3d& v1, Vector3d& w1) {
    v1 = Vector3d(vt, 0, vn);
    w1 = Vector3d::Zero();
    Vector3d v2 = Vector3d::Zero(), w2 = Vector3d::Zero();
    return lp::collide({e, mu}, Vector3d::UnitZ(), {v1, w1, 1.0, 1.0}, {v2, w2, 1.0, 1.0});
  };
  Vector3d vb, wb, va, wa;
  EXPECT_EQ(run(crit * vn * (1 - eps), vb, wb), lp::ContactOutcome::Sticking);
  EXPECT_EQ(run(crit * vn * (1 + eps), va, wa), lp::ContactOutcome::Sliding);
  // The outcomes differ by the O(eps) change of input only (~1e-9); 1e-8 bounds it.
  expect_vec(vb, va, 1e-8);
  expect_vec(wb, wa, 1e-8);
}

TEST(CollisionModel, SphereWallHeadOnAndOblique) {
  const double a = 0.5, e = 0.8, mu = 0.15;
  const Vector3d n(0, 0, -1); // the floor is below the sphere
  {                           // head-on: v_n' = -e v_n
    Vector3d v(0, 0, -2.0), w = Vector3d::Zero();
    lp::collide_with_wall({e, mu}, n, v, w, a);
    expect_vec(v, Vector3d(0, 0, 2.0 * e));
    expect_vec(w, Vector3d::Zero());
  }
  { // sticking (vt/vn = 0.3 < 3.5 mu (1+e) = 0.945): v_t' = (5/7) v_t and the sphere rolls after
    Vector3d v(0.3, 0, -1.0), w = Vector3d::Zero();
    ASSERT_EQ(lp::collide_with_wall({e, mu}, n, v, w, a), lp::ContactOutcome::Sticking);
    expect_vec(v, Vector3d(5.0 / 7.0 * 0.3, 0, e));
    // w' = -(5/(7a)) n × G_t with G_t = (0.3, 0, 0): n × x = -y... (0,0,-1) × (1,0,0) = (0,-1,0).
    expect_vec(w, Vector3d(0, 5.0 / (7.0 * a) * 0.3, 0));
    const Vector3d contact_velocity = v + w.cross(a * n);
    EXPECT_NEAR(contact_velocity.x(), 0.0, kTol);
    EXPECT_NEAR(contact_velocity.y(), 0.0, kTol);
  }
  { // sliding (vt/vn = 2): v_t' = v_t - mu (1+e) v_n, w' = -(5/(2a)) (1+e) v_n mu n × t
    Vector3d v(2.0, 0, -1.0), w = Vector3d::Zero();
    ASSERT_EQ(lp::collide_with_wall({e, mu}, n, v, w, a), lp::ContactOutcome::Sliding);
    expect_vec(v, Vector3d(2.0 - mu * (1 + e), 0, e));
    expect_vec(w, Vector3d(0, 2.5 / a * (1 + e) * mu, 0));
  }
  { // spin alone: a sphere spinning on contact with vn > 0 gets its slip reduced
    Vector3d v(0, 0, -1.0), w(0, 4.0, 0);
    lp::collide_with_wall({e, mu}, n, v, w, a);
    EXPECT_LT(std::abs((v + w.cross(a * n)).x()), 4.0 * a);
  }
}

TEST(CollisionModel, WallEqualsImmobileSphereLimit) {
  const lp::CollisionModel m{0.7, 0.3};
  const Vector3d n = Vector3d(0.3, -0.4, 0.5).normalized();
  Vector3d v(1.0, 0.2, 0.9), w(0.1, -0.3, 0.2);
  Vector3d vw = v, ww = w;
  Vector3d v2 = Vector3d::Zero(), w2 = Vector3d::Zero();
  lp::collide(m, n, {v, w, 0.6, 0.25}, {v2, w2, 3.0, 0.0});
  lp::collide_with_wall(m, n, vw, ww, 0.6);
  expect_vec(v, vw);
  expect_vec(w, ww);
  expect_vec(v2, Vector3d::Zero()); // the immobile partner is unchanged
  expect_vec(w2, Vector3d::Zero());
}

TEST(CollisionModel, NoEventWhenSeparating) {
  Vector3d v1(0, 0, -1), w1(1, 2, 3), v2 = Vector3d::Zero(), w2 = Vector3d::Zero();
  const Vector3d v1_0 = v1, w1_0 = w1;
  EXPECT_EQ(lp::collide({1.0, 0.5}, Vector3d::UnitZ(), {v1, w1, 1.0, 1.0}, {v2, w2, 1.0, 1.0}),
            lp::ContactOutcome::None);
  EXPECT_EQ(v1, v1_0);
  EXPECT_EQ(w1, w1_0);
}

TEST(CollisionModel, RandomCollisionsConserveMomentaAndNeverGainEnergy) {
  lp::Random rng(42);
  int sticking = 0, sliding = 0;
  for (int k = 0; k < 5000; ++k) {
    const double a1 = rng.uniform(0.5, 2.0), a2 = rng.uniform(0.5, 2.0);
    const double m1 = rng.uniform(0.5, 3.0), m2 = rng.uniform(0.5, 3.0);
    const double e = rng.uniform(0.0, 1.0), mu = rng.uniform(0.0, 0.5);
    const Vector3d n = Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vector3d x1(rng.normal(), rng.normal(), rng.normal());
    const Vector3d x2 = x1 + (a1 + a2) * n;
    Vector3d v1(rng.normal(), rng.normal(), rng.normal()), v2(rng.normal(), rng.normal(), rng.normal());
    Vector3d w1(rng.normal(), rng.normal(), rng.normal()), w2(rng.normal(), rng.normal(), rng.normal());
    const double I1 = 0.4 * m1 * a1 * a1, I2 = 0.4 * m2 * a2 * a2;
    auto P = [&] { return Vector3d(m1 * v1 + m2 * v2); };
    auto L = [&] { return Vector3d(m1 * x1.cross(v1) + m2 * x2.cross(v2) + I1 * w1 + I2 * w2); };
    auto E = [&] {
      return 0.5 *
             (m1 * v1.squaredNorm() + m2 * v2.squaredNorm() + I1 * w1.squaredNorm() + I2 * w2.squaredNorm());
    };
    const double gn0 = (v1 - v2).dot(n);
    const Vector3d P0 = P(), L0 = L();
    const double E0 = E();
    const auto out = lp::collide({e, mu}, n, {v1, w1, a1, 1.0 / m1}, {v2, w2, a2, 1.0 / m2});
    if (gn0 <= 0.0) {
      EXPECT_EQ(out, lp::ContactOutcome::None);
      continue;
    }
    sticking += out == lp::ContactOutcome::Sticking;
    sliding += out == lp::ContactOutcome::Sliding;
    // Random O(1) inputs: momenta and energy are sums of O(10) terms; 1e-12 is round-off headroom.
    expect_vec(P(), P0, 1e-12);
    expect_vec(L(), L0, 1e-12);
    EXPECT_LE(E(), E0 * (1 + 1e-14));
    EXPECT_NEAR((v1 - v2).dot(n), -e * gn0, 1e-12);
  }
  // Both branches were exercised many times (about 1/4 : 3/4 for these ranges).
  EXPECT_GT(sticking, 300);
  EXPECT_GT(sliding, 1000);
}
