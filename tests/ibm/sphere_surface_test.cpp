// Sphere surface markers: count, weights, and nearest-neighbour spacing for the radii the paper uses
// (6 and 7) and a smaller and a larger one.
#include "ibm/sphere_surface.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace lbmix::ibm {
namespace {

constexpr double spacing = 0.7; // the paper's surface point spacing, in grid spacings

class SphereSurface : public ::testing::TestWithParam<double> {};

TEST_P(SphereSurface, CountWeightsAndSpacing) {
  const double R = GetParam();
  const MarkerTemplate t = sphere_markers(R, spacing);
  const double area = 4.0 * std::numbers::pi * R * R;
  EXPECT_EQ(static_cast<double>(t.size()), std::round(area / (spacing * spacing)));
  EXPECT_EQ(static_cast<int>(t.size()), sphere_marker_count(R, spacing));

  double total = 0, radius_err = 0;
  Vec3 moment{};
  for (std::size_t l = 0; l < t.size(); ++l) {
    total += t.area[l];
    const double r = std::hypot(t.position[0][l], t.position[1][l], t.position[2][l]);
    radius_err = std::max(radius_err, std::fabs(r - R));
    for (int d = 0; d < 3; ++d)
      moment[d] += t.area[l] * t.position[d][l];
  }
  // Sum of N equal weights area/N: relative round-off ~N·1e-16 ≤ 1e-12.
  EXPECT_NEAR(total, area, 1e-12 * area);
  // Points are R·(unit vector); |unit vector| = 1 to a few ulp.
  EXPECT_LT(radius_err, 1e-13 * R);
  // The area-weighted centroid should sit at the centre, else a uniform marker force would exert a
  // spurious torque about it. The spiral is symmetric in z and nearly so in x, y (its azimuths are
  // equidistributed, with an O(1/N) discrepancy); 0.02 grid spacings is far below what matters for a
  // torque and far above what the spiral gives.
  const double centroid = std::hypot(moment[0], moment[1], moment[2]) / total;
  EXPECT_LT(centroid, 0.02);

  const SpacingStats s = nearest_neighbour_stats(t);
  std::printf("radius %4.1f: %5zu markers, nearest neighbour min %.4f mean %.4f max %.4f, centroid %.2e\n", R,
              t.size(), s.min, s.mean, s.max, centroid);
  RecordProperty("markers", static_cast<int>(t.size()));
  RecordProperty("nn_min", std::to_string(s.min));
  RecordProperty("nn_max", std::to_string(s.max));
  // Near-uniform spacing: the largest gap must stay at most the nominal spacing (so no hole wider
  // than 0.7 h opens; the no-slip layer leaks where gaps approach the kernel width), and the closest
  // pair no nearer than 0.85 of it (clustered markers would over-weight a patch). The golden spiral
  // meets both with margin (about 0.87 s and 0.99 s).
  EXPECT_GE(s.min, 0.85 * spacing);
  EXPECT_LE(s.max, 1.0 * spacing);
  EXPECT_LE(s.min, s.mean);
  EXPECT_LE(s.mean, s.max);
}

INSTANTIATE_TEST_SUITE_P(PaperRadii, SphereSurface, ::testing::Values(3.0, 6.0, 7.0, 12.0));

TEST(SphereSurfaceInput, RejectsNonPositiveSizes) {
  EXPECT_THROW(sphere_markers(0.0, 0.7), std::invalid_argument);
  EXPECT_THROW(sphere_markers(6.0, -1.0), std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
