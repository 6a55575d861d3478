// Lubrication force vs the paper's Eq. 4 in the three ranges, for unequal radii and against walls.
#include "particles/lubrication.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
const lp::Box kBox = lp::Box::walls(Vector3d::Constant(-50.0), Vector3d::Constant(50.0));
constexpr double kPi = std::numbers::pi;

// Force on sphere j (index 1) of two spheres along x, gap s, closing speed u (sphere j moving
// toward i at speed u, i at rest).
Vector3d pair_force_on_j(double ai, double aj, double s, double u, const lp::LubricationParams& p,
                         Vector3d* on_i = nullptr) {
  lp::SphereSet set;
  set.add(Vector3d(-10, 0, 0), ai, 1.0);
  set.add(Vector3d(-10 + ai + aj + s, 0, 0), aj, 1.0, 0, Vector3d(-u, 0, 0));
  std::vector<Vector3d> f(2);
  lp::LubricationForces lub(p);
  lub.compute(set, kBox, f);
  if (on_i)
    *on_i = f[0];
  return f[1];
}
} // namespace

TEST(Lubrication, UnequalRadiiAllThreeRanges) {
  // a_i = 6, a_j = 7 (the paper's bidisperse radii), mu = 0.003, reference radius a0 = 6:
  // s0 = 1.2, s1 = 1.2e-3. Closing speed u = 0.01, so n·Δu = -u (n from i to j along +x).
  lp::LubricationParams p;
  p.viscosity = 0.003;
  p.reference_radius = 6.0;
  const double ai = 6.0, aj = 7.0, u = 0.01, s0 = 1.2, s1 = 1.2e-3;
  const double K = ai * ai * aj * aj / ((ai + aj) * (ai + aj));
  auto eq4 = [&](double s) { return 6 * kPi * 0.003 * K * (1 / std::max(s, s1) - 1 / s0) * (-u); };
  // Beyond s0: zero.
  EXPECT_EQ(pair_force_on_j(ai, aj, 1.5, u, p).norm(), 0.0);
  // s1 < s <= s0: Eq. 4; F_j = -F_lub n = +|F| x pushes j away from i (opposes the approach).
  for (double s : {1.0, 0.3, 0.05, 0.002}) {
    Vector3d fi;
    const Vector3d fj = pair_force_on_j(ai, aj, s, u, p, &fi);
    // Relative 1e-12: one formula evaluated with the gap rebuilt from positions (rounding ~1e-15 in
    // s, relative error ~1e-15/s <= 1e-12 at s = 0.002).
    EXPECT_NEAR(fj.x(), -eq4(s), 1e-12 * std::abs(eq4(s)));
    EXPECT_GT(fj.x(), 0.0);
    EXPECT_NEAR(fj.y(), 0.0, 1e-30);
    EXPECT_EQ(fi.x(), -fj.x()); // action = reaction
  }
  // s <= s1: saturated at the s1 value, also for (round-off) overlap.
  const double sat = -eq4(s1);
  for (double s : {1.0e-3, 1e-5, 0.0})
    EXPECT_NEAR(pair_force_on_j(ai, aj, s, u, p).x(), sat, 1e-12 * sat); // as above
  // Separating spheres are pulled together (sign of n·Δu).
  EXPECT_LT(pair_force_on_j(ai, aj, 0.1, -u, p).x(), 0.0);
}

TEST(Lubrication, ScalarFormulaAndWallLimit) {
  const double mu = 0.01, inf = std::numeric_limits<double>::infinity();
  // Equal radii a: K = a^2/4.
  EXPECT_DOUBLE_EQ(lp::lubrication_magnitude(mu, 2.0, 2.0, 0.1, -1.0, 0.4, 4e-4),
                   6 * kPi * mu * 1.0 * (1 / 0.1 - 1 / 0.4) * -1.0);
  // Wall: a_i -> infinity gives K = a_j^2; also the large-a_i limit of the sphere formula.
  const double wall = lp::lubrication_magnitude(mu, inf, 2.0, 0.1, -1.0, 0.4, 4e-4);
  EXPECT_DOUBLE_EQ(wall, 6 * kPi * mu * 4.0 * (1 / 0.1 - 1 / 0.4) * -1.0);
  // K(1e8, 2) = 4 (1 - 4e-8 + ...): the sphere formula approaches the wall value to ~1e-8 relative.
  EXPECT_NEAR(lp::lubrication_magnitude(mu, 1e8, 2.0, 0.1, -1.0, 0.4, 4e-4), wall, 1e-7 * std::abs(wall));
  EXPECT_EQ(lp::lubrication_magnitude(mu, inf, 2.0, 0.41, -1.0, 0.4, 4e-4), 0.0);
}

TEST(Lubrication, SphereNearFloorAndCeiling) {
  // Radius 6 above the floor z = -50 with gap 0.3, falling at 0.02; s0 = 0.2 * 6 (smaller-radius
  // scaling, the default): F_z = +6 pi mu a^2 (1/0.3 - 1/1.2) * 0.02 (upward, opposing the fall).
  lp::LubricationParams p;
  p.viscosity = 0.003;
  lp::SphereSet s;
  s.add(Vector3d(0, 0, -50 + 6 + 0.3), 6.0, 1.0, 0, Vector3d(0, 0, -0.02));
  s.add(Vector3d(0, 10, 50 - 6 - 1e-5), 6.0, 1.0, 0,
        Vector3d(0, 0, 0.02)); // rising, saturated at the ceiling
  std::vector<Vector3d> f(2);
  lp::LubricationForces lub(p);
  lub.compute(s, kBox, f);
  const double want0 = 6 * kPi * 0.003 * 36.0 * (1 / 0.3 - 1 / 1.2) * 0.02;
  const double want1 = 6 * kPi * 0.003 * 36.0 * (1 / 1.2e-3 - 1 / 1.2) * 0.02;
  // Gap rebuilt from positions of size 50: rounding ~1e-14 in s, i.e. 1e-13 relative at s = 0.3;
  // the saturated value does not depend on s.
  EXPECT_NEAR(f[0].z(), want0, 1e-12 * want0);
  EXPECT_NEAR(f[1].z(), -want1, 1e-12 * want1);
  EXPECT_EQ(f[0].x(), 0.0);
  EXPECT_EQ(lub.active_walls(), 2u);
  EXPECT_EQ(lub.active_pairs(), 0u);
}

TEST(Lubrication, PeriodicImagePair) {
  // Two spheres on either side of a periodic face interact through the image.
  lp::LubricationParams p;
  p.viscosity = 1.0;
  const lp::Box box = lp::Box::periodic_box(Vector3d::Zero(), Vector3d::Constant(30.0));
  lp::SphereSet s;
  s.add(Vector3d(0.5, 5, 5), 1.0, 1.0, 0, Vector3d(-0.1, 0, 0)); // moving toward the face at x = 0
  s.add(Vector3d(27.6, 5, 5), 1.0, 1.0);
  std::vector<Vector3d> f(2);
  lp::LubricationForces lub(p);
  lub.compute(s, box, f);
  // Gap: image of sphere 1 at 27.6 - 30 = -2.4; distance 2.9 - 2 = 0.9 > s0 = 0.2: none.
  EXPECT_EQ(lub.active_pairs(), 0u);
  s.position[1] = Vector3d(28.4, 5, 5); // image at -1.6: gap 2.1 - 2 = 0.1
  lub.compute(s, box, f);
  ASSERT_EQ(lub.active_pairs(), 1u);
  // n from sphere 0 to the image of 1 is -x; Δu = u1 - u0 = +0.1 x, n·Δu = -0.1 (approach).
  // Force on 0 = F n with F = 6 pi (1/4) (1/0.1 - 1/0.2)(-0.1) < 0, i.e. along +x: pushed away.
  const double F = 6 * kPi * 0.25 * (1 / 0.1 - 1 / 0.2) * -0.1;
  EXPECT_NEAR(f[0].x(), -F, 1e-12 * std::abs(F)); // gap from positions of size 30: ~1e-13 relative
  EXPECT_NEAR(f[1].x(), F, 1e-12 * std::abs(F));
}

TEST(Lubrication, RejectsBadParameters) {
  lp::LubricationParams p;
  p.s1_over_a = 0.3; // above s0
  EXPECT_THROW(lp::LubricationForces{p}, std::invalid_argument);
}
