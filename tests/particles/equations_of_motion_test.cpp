// The explicit Euler velocity update and the sphere-set bookkeeping it relies on.
#include "particles/equations_of_motion.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

TEST(EquationsOfMotion, ExplicitEulerWithMassAndInertiaOfSolidSpheres) {
  lp::SphereSet s;
  s.add(Vector3d::Zero(), 2.0, 3.0);                                                 // mobile
  s.add(Vector3d(5, 0, 0), 1.0, 1.0, 1, Vector3d(1, 0, 0), Vector3d::Zero(), false); // driven
  const double m = 3.0 * 4.0 / 3.0 * std::numbers::pi * 8.0, I = 0.4 * m * 4.0;
  EXPECT_DOUBLE_EQ(s.mass(0), m);
  EXPECT_DOUBLE_EQ(s.moment_of_inertia(0), I);
  const std::vector<Vector3d> F{Vector3d(1, 2, 3), Vector3d(7, 7, 7)};
  const std::vector<Vector3d> T{Vector3d(0, 0, 4), Vector3d(7, 7, 7)};
  lp::apply_forces(s, 0.5, F, T);
  // One multiply-add each: exact to the last bit or one rounding.
  EXPECT_DOUBLE_EQ(s.velocity[0].y(), 0.5 * 2 / m);
  EXPECT_DOUBLE_EQ(s.angular_velocity[0].z(), 0.5 * 4 / I);
  EXPECT_EQ(s.velocity[1], Vector3d(1, 0, 0)); // immobile: untouched
  lp::apply_acceleration(s, 2.0, Vector3d(0, 0, -1));
  EXPECT_DOUBLE_EQ(s.velocity[0].z(), 0.5 * 3 / m - 2.0);
  EXPECT_EQ(s.velocity[1].z(), 0.0);
  const std::vector<Vector3d> short_f(1);
  EXPECT_THROW(lp::apply_forces(s, 0.1, short_f, short_f), std::invalid_argument);
  EXPECT_THROW(s.add(Vector3d::Zero(), -1.0, 1.0), std::invalid_argument);
}
