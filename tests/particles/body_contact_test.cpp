// Sphere-body contact (impeller rule): reversal of the normal relative velocity on first overlap only.
#include "particles/body_contact.hpp"

#include <gtest/gtest.h>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
// A plane body occupying z < h, moving with velocity (ub_x, 0, ub_z): outward normal +z.
struct MovingPlane {
  double h = 0.0;
  Vector3d u = Vector3d::Zero();
  lp::BodySurfacePoint operator()(const Vector3d& x) const { return {x.z() - h, Vector3d::UnitZ(), u}; }
};
} // namespace

TEST(BodyContact, OverlapReversesNormalRelativeVelocityWheneverApproaching) {
  lp::SphereSet s;
  s.add(Vector3d(0, 0, 0.9), 1.0, 1.0, 0, Vector3d(0.3, 0.1, -0.5)); // overlaps the plane z < 0 by 0.1
  s.add(Vector3d(5, 0, 3.0), 1.0, 1.0, 0, Vector3d(0, 0, -0.5));     // clear of it
  lp::BodyContact contact;
  MovingPlane plane{0.0, Vector3d(0.2, 0, 0.1)};
  auto st = contact.apply(s, plane);
  // u_r = (u_p - u_b)·n = -0.5 - 0.1 = -0.6; u~ = u - 2 u_r n: z: -0.5 + 1.2 = 0.7. Tangential unchanged.
  EXPECT_EQ(st.new_contacts, 1u);
  EXPECT_EQ(st.reversals, 1u);
  EXPECT_EQ(st.in_contact, 1u);
  EXPECT_NEAR(st.max_overlap_over_radius, 0.1, 1e-15); // 1 - 0.9 in double
  EXPECT_NEAR(s.velocity[0].z(), 0.7, 1e-15);          // two roundings of O(1) numbers
  EXPECT_EQ(s.velocity[0].x(), 0.3);
  EXPECT_EQ(s.velocity[0].y(), 0.1);
  EXPECT_EQ(s.velocity[1], Vector3d(0, 0, -0.5));
  // Still overlapping next step, separating: left alone.
  st = contact.apply(s, plane);
  EXPECT_EQ(st.new_contacts, 0u);
  EXPECT_EQ(st.reversals, 0u);
  EXPECT_NEAR(s.velocity[0].z(), 0.7, 1e-15);
  // Still overlapping, approaching again (say the fluid pushed it): reversed again, not a new contact.
  s.velocity[0].z() = -0.2;
  st = contact.apply(s, plane);
  EXPECT_EQ(st.new_contacts, 0u);
  EXPECT_EQ(st.reversals, 1u);
  EXPECT_NEAR(s.velocity[0].z(), -0.2 - 2.0 * (-0.2 - 0.1), 1e-15);
  EXPECT_EQ(contact.state()[0], 1);
  // Overlap ends: the state is cleared and a later overlap reverses again.
  s.position[0].z() = 1.5;
  contact.apply(s, plane);
  EXPECT_EQ(contact.state()[0], 0);
  s.position[0].z() = 0.95;
  s.velocity[0].z() = -0.2;
  st = contact.apply(s, plane);
  EXPECT_EQ(st.new_contacts, 1u);
  EXPECT_EQ(st.reversals, 1u);
  EXPECT_NEAR(s.velocity[0].z(), -0.2 - 2.0 * (-0.2 - 0.1), 1e-15);
}

TEST(BodyContact, SeparatingSphereIsMarkedButNotReversed) {
  // The body sweeps over a sphere that already moves away from it faster than the surface.
  lp::SphereSet s;
  s.add(Vector3d(0, 0, 0.5), 1.0, 1.0, 0, Vector3d(0, 0, 0.4));
  lp::BodyContact contact;
  const auto st = contact.apply(s, MovingPlane{0.0, Vector3d(0, 0, 0.1)});
  EXPECT_EQ(st.new_contacts, 1u);
  EXPECT_EQ(st.reversals, 0u);
  EXPECT_EQ(s.velocity[0].z(), 0.4);
  EXPECT_EQ(contact.state()[0], 1);
}
