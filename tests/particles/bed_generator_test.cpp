// The settled bed: the paper's base case, and a small bidisperse one.
#include "particles/bed_generator.hpp"

#include "particles/neighbour_search.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

using lbmix::particles::test::max_overlap;

TEST(BedGenerator, BaseCaseBedIsAboutEightRadiiThickRandomPacking) {
  // 3600 spheres of radius 6 on the 360 x 360 floor of the tank (walls at -0.5 and 359.5).
  lp::BedConfig cfg; // the defaults are the base case
  const lp::BedResult bed = lp::generate_bed(cfg);
  ASSERT_EQ(bed.spheres.size(), 3600u);
  EXPECT_TRUE(bed.settled);
  const double a = 6.0;
  // The paper: "about four layers, 8a thick"; issue 4 asks 8a +- 1.5a and a packing fraction of a
  // random packing (0.50 loose to 0.64 random close packing).
  EXPECT_NEAR(bed.bed_height / a, 8.0, 1.5);
  EXPECT_GE(bed.packing_fraction, 0.50);
  EXPECT_LE(bed.packing_fraction, 0.64);
  // The interior is a random packing too (at most random close packing; 0.66 allows for the
  // measurement slab's finite thickness).
  EXPECT_GE(bed.interior_packing_fraction, 0.55);
  EXPECT_LE(bed.interior_packing_fraction, 0.66);
  EXPECT_LT(max_overlap(bed.spheres, cfg.box), 1e-10); // hard spheres: round-off only
  for (std::size_t i = 0; i < bed.spheres.size(); ++i)
    EXPECT_EQ(bed.spheres.velocity[i], Vector3d::Zero());
  // Nothing is left hanging above the bed: the highest top within ~2 a of the mean surface.
  EXPECT_LT(bed.max_top - bed.bed_height, 3.0 * a);
}

TEST(BedGenerator, BidisperseMixIsDeterministicForASeed) {
  lp::BedConfig cfg;
  cfg.box = lp::Box{Vector3d(-0.5, -0.5, -0.5), Vector3d(59.5, 59.5, 199.5), {true, true, false}};
  cfg.spheres = 80;
  cfg.kinds = {lp::SphereKind{6.0, 2.5, 0.75, 0}, lp::SphereKind{7.0, 2.5, 0.25, 1}};
  cfg.seed = 3;
  const lp::BedResult a = lp::generate_bed(cfg);
  const lp::BedResult b = lp::generate_bed(cfg);
  ASSERT_EQ(a.spheres.size(), 80u);
  std::size_t big = 0;
  for (std::size_t i = 0; i < a.spheres.size(); ++i) {
    big += a.spheres.type[i] == 1;
    EXPECT_EQ(a.spheres.radius[i], a.spheres.type[i] == 1 ? 7.0 : 6.0);
    EXPECT_EQ(a.spheres.position[i], b.spheres.position[i]);
  }
  EXPECT_EQ(big, 20u);
  // Mixed at random: the big ones are not all at the start or end of the list.
  std::size_t big_first_half = 0;
  for (std::size_t i = 0; i < 40; ++i)
    big_first_half += a.spheres.type[i] == 1;
  EXPECT_GT(big_first_half, 3u);
  EXPECT_LT(big_first_half, 17u);
  EXPECT_LT(max_overlap(a.spheres, cfg.box), 1e-10);
  EXPECT_GT(a.packing_fraction, 0.4); // a thin bed on a periodic floor, still a packing
}

TEST(BedGenerator, RejectsBadConfiguration) {
  lp::BedConfig cfg;
  cfg.kinds.clear();
  EXPECT_THROW(lp::generate_bed(cfg), std::invalid_argument);
  cfg = lp::BedConfig{};
  cfg.box.periodic[2] = true;
  EXPECT_THROW(lp::generate_bed(cfg), std::invalid_argument);
  cfg = lp::BedConfig{};
  cfg.box.hi[2] = 50.0; // too low for the poured layer
  EXPECT_THROW(lp::generate_bed(cfg), std::invalid_argument);
}
