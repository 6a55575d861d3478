// Posing markers from rigid-body state (all bodies or a range of them), and per-body force and
// torque sums.
#include "ibm/rigid_bodies.hpp"
#include "ibm/sphere_surface.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <stdexcept>

namespace lbmix::ibm {
namespace {

Vec3 apply(const Mat3& R, const Vec3& x) {
  return {R[0] * x[0] + R[1] * x[1] + R[2] * x[2], R[3] * x[0] + R[4] * x[1] + R[5] * x[2],
          R[6] * x[0] + R[7] * x[1] + R[8] * x[2]};
}

TEST(RigidBodies, RotationsAreOrthonormalAndAgree) {
  const Vec3 axis{0.48, 0.6, 0.64}; // unit length
  const double angle = 0.9;
  const Mat3 A = rotation_about_axis(axis, angle);
  const double s = std::sin(angle / 2);
  const Mat3 B = rotation_from_quaternion({std::cos(angle / 2), s * axis[0], s * axis[1], s * axis[2]});
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(A[i], B[i], 1e-15); // same rotation, a few ulp apart
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int k = 0; k < 3; ++k)
        dot += A[3 * i + k] * A[3 * j + k];
      EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-15);
    }
  const Vec3 r = apply(A, axis); // the axis is fixed
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(r[d], axis[d], 1e-15);
}

TEST(RigidBodies, PoseGivesRigidSurfaceVelocity) {
  RigidBodies bodies;
  const auto sphere = bodies.add_template(sphere_markers(4.0, 0.7));
  MarkerTemplate blade; // a generic marker set, like an impeller blade
  blade.add({1.0, 0.0, 0.0}, 0.3);
  blade.add({2.0, 0.5, -0.5}, 0.2);
  const auto tb = bodies.add_template(blade);
  const Mat3 R = rotation_about_axis({0.0, 0.0, 1.0}, std::numbers::pi / 2);
  bodies.add_body(sphere, {10.0, 11.0, 12.0}, {0.01, 0.0, -0.02}, {0.0, 0.003, 0.001});
  bodies.add_body(tb, {-1.0, 2.0, 3.0}, {0.0, 0.0, 0.0}, {0.0, 0.0, -0.05}, R);
  MarkerSet m;
  pose_markers(bodies, m);
  ASSERT_EQ(m.size(), bodies.marker_count());
  ASSERT_EQ(bodies.marker_begin[1], bodies.templates[sphere].size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const MarkerTemplate& t = bodies.templates[bodies.template_id[b]];
    for (std::size_t k = 0; k < t.size(); ++k) {
      const std::size_t l = bodies.marker_begin[b] + k;
      EXPECT_EQ(m.body[l], static_cast<int>(b));
      EXPECT_EQ(m.area[l], t.area[k]);
      const Vec3 arm = apply(bodies.rotation[b], {t.position[0][k], t.position[1][k], t.position[2][k]});
      const Vec3 w{bodies.omega[0][b], bodies.omega[1][b], bodies.omega[2][b]};
      const Vec3 rot{w[1] * arm[2] - w[2] * arm[1], w[2] * arm[0] - w[0] * arm[2],
                     w[0] * arm[1] - w[1] * arm[0]};
      for (int d = 0; d < 3; ++d) {
        // One multiply-add chain per component: a few ulp of values of order 10.
        EXPECT_NEAR(m.position[d][l], bodies.centre[d][b] + arm[d], 1e-13);
        EXPECT_NEAR(m.u_target[d][l], bodies.velocity[d][b] + rot[d], 1e-16);
      }
    }
  }
  // The blade's first marker, body-frame (1,0,0), is turned a quarter about z to (0,1,0).
  const std::size_t l = bodies.marker_begin[1];
  EXPECT_NEAR(m.position[0][l], -1.0, 1e-15);
  EXPECT_NEAR(m.position[1][l], 3.0, 1e-15);
  EXPECT_NEAR(m.u_target[0][l], 0.05, 1e-16); // Ω × r = (0,0,-0.05) × (0,1,0) = (0.05,0,0)
}

TEST(RigidBodies, PosingARangeOfBodiesWritesTheirMarkersAsTheWholePoseDoesAndNoOthers) {
  RigidBodies bodies;
  const auto sphere = bodies.add_template(sphere_markers(3.0, 0.8));
  for (int b = 0; b < 4; ++b)
    bodies.add_body(sphere, {5.0 + b, 6.0 - b, 7.0 + 0.5 * b}, {0.01 * b, -0.002, 0.003},
                    {0.001, -0.002 * b, 0.0005}, rotation_about_axis({0.0, 0.6, 0.8}, 0.3 * b));
  MarkerSet whole, part;
  pose_markers(bodies, whole);
  part.resize(bodies.marker_count());
  constexpr double sentinel = -12345.0;
  for (int d = 0; d < 3; ++d)
    std::fill(part.position[d].begin(), part.position[d].end(), sentinel);
  pose_markers(bodies, part, 1, 3);
  for (std::size_t l = 0; l < bodies.marker_count(); ++l) {
    const bool posed = l >= bodies.marker_begin[1] && l < bodies.marker_begin[3];
    for (int d = 0; d < 3; ++d) {
      if (posed) {
        EXPECT_EQ(part.position[d][l], whole.position[d][l]) << l;
        EXPECT_EQ(part.u_target[d][l], whole.u_target[d][l]) << l;
      } else {
        EXPECT_EQ(part.position[d][l], sentinel) << l;
      }
    }
    if (posed) {
      EXPECT_EQ(part.area[l], whole.area[l]);
      EXPECT_EQ(part.body[l], whole.body[l]);
    }
  }
  MarkerSet small;
  EXPECT_THROW(pose_markers(bodies, small, 0, 1), std::invalid_argument); // not sized for the bodies
}

TEST(RigidBodies, LoadsAreMinusTheMarkerForceAndTorque) {
  RigidBodies bodies;
  MarkerTemplate pair;
  pair.add({1.0, 0.0, 0.0}, 1.0);
  pair.add({-1.0, 0.0, 0.0}, 1.0);
  bodies.add_body(bodies.add_template(pair), {5.0, 5.0, 5.0});
  MarkerSet m;
  pose_markers(bodies, m);
  // Markers push the fluid +y at x = +1 and -y at x = -1 (a couple about z) and +z at both.
  m.force[1][0] = 2.0;
  m.force[1][1] = -2.0;
  m.force[2][0] = m.force[2][1] = 1.0;
  BodyLoads loads;
  const double h = 0.5; // ΔV = A h
  body_loads(bodies, m, h, loads);
  EXPECT_DOUBLE_EQ(loads.force[0][0], 0.0);
  EXPECT_DOUBLE_EQ(loads.force[1][0], 0.0);
  EXPECT_DOUBLE_EQ(loads.force[2][0], -2.0 * h);
  // Torque of the markers on the fluid, Σ r × F ΔV: r = (1,0,0), F = (0,2,1) gives (0,-1,2);
  // r = (-1,0,0), F = (0,-2,1) gives (0,1,2); the sum is (0,0,4)·h, and the body feels minus that.
  EXPECT_DOUBLE_EQ(loads.torque[0][0], 0.0);
  EXPECT_DOUBLE_EQ(loads.torque[1][0], 0.0);
  EXPECT_DOUBLE_EQ(loads.torque[2][0], -4.0 * h);
}

TEST(RigidBodies, OneBodyPosedIntoItsOwnSetAndItsLoadAreTheWholeSetsToTheBit) {
  // The coupled step poses each sphere into a scratch set and takes its load there: the same values
  // as posing every body and summing their loads over the whole set (the same arithmetic, in the
  // same order).
  RigidBodies bodies;
  const auto small = bodies.add_template(sphere_markers(2.5, 0.8));
  const auto large = bodies.add_template(sphere_markers(4.0, 0.7));
  for (int b = 0; b < 5; ++b)
    bodies.add_body(b % 2 ? large : small, {5.0 + 1.3 * b, 6.0 - b, 7.0 + 0.5 * b}, {0.01 * b, -0.002, 0.003},
                    {0.001, -0.002 * b, 0.0005}, rotation_about_axis({0.0, 0.6, 0.8}, 0.3 * b + 0.1));
  MarkerSet whole;
  pose_markers(bodies, whole);
  // Forces that differ per marker and per axis (any values: only the sums are compared).
  for (std::size_t l = 0; l < whole.size(); ++l)
    for (int d = 0; d < 3; ++d)
      whole.force[d][l] = std::sin(0.37 * double(l) + 1.1 * d) * (1.0 + 0.01 * double(l % 7));
  BodyLoads all;
  body_loads(bodies, whole, 0.9, all);
  BodyLoads one;
  for (int d = 0; d < 3; ++d) {
    one.force[d].assign(bodies.size(), -7.0);
    one.torque[d].assign(bodies.size(), -7.0);
  }
  MarkerSet own;
  own.resize(3); // resized to each body's count
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    pose_body_into(bodies, b, own);
    ASSERT_EQ(own.size(), bodies.marker_count(b));
    const std::size_t m0 = bodies.marker_begin[b];
    for (std::size_t k = 0; k < own.size(); ++k) {
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(own.position[d][k], whole.position[d][m0 + k]) << b << " " << k;
        EXPECT_EQ(own.u_target[d][k], whole.u_target[d][m0 + k]) << b << " " << k;
        own.force[d][k] = whole.force[d][m0 + k];
      }
      EXPECT_EQ(own.area[k], whole.area[m0 + k]);
      EXPECT_EQ(own.body[k], whole.body[m0 + k]);
    }
    if (b == 2)
      continue; // left for the range below
    body_load(bodies, b, own, 0, 0.9, one);
  }
  // The range version fills body 2 alone and leaves the others as they are.
  BodyLoads before = one;
  body_loads(bodies, whole, 0.9, one, 2, 3);
  for (std::size_t b = 0; b < bodies.size(); ++b)
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(one.force[d][b], all.force[d][b]) << b;
      EXPECT_EQ(one.torque[d][b], all.torque[d][b]) << b;
      if (b != 2) {
        EXPECT_EQ(one.force[d][b], before.force[d][b]) << b;
      }
    }
  EXPECT_THROW(body_loads(bodies, whole, 0.9, one, 4, 6), std::invalid_argument); // past the bodies
  BodyLoads unsized;
  EXPECT_THROW(body_loads(bodies, whole, 0.9, unsized, 0, 1), std::invalid_argument);
  MarkerSet three;
  three.resize(3); // fewer than a body's markers
  EXPECT_THROW(body_load(bodies, 1, three, 0, 0.9, one), std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
