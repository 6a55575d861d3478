#include "lbm/lattice.hpp"

#include <gtest/gtest.h>
#include <stdexcept>
#include <string>

using namespace lbmix::lbm;

namespace {
std::string error_of(const LatticeConfig& cfg) {
  try {
    validate(cfg);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
} // namespace

TEST(Config, RejectsTauAtOrBelowHalf) {
  LatticeConfig cfg;
  cfg.collision.tau = 0.5;
  EXPECT_NE(error_of(cfg).find("tau > 0.5"), std::string::npos);
  cfg.collision.tau = 0.3;
  EXPECT_THROW(Lattice<double>{cfg}, std::invalid_argument);
}

TEST(Config, RejectsUnpairedPeriodicFace) {
  LatticeConfig cfg;
  cfg.boundaries.faces[YMinus].type = FaceType::Wall;
  EXPECT_NE(error_of(cfg).find("y faces"), std::string::npos);
}

TEST(Config, RejectsBadSizesAndRates) {
  LatticeConfig cfg;
  cfg.size = {8, 0, 8};
  EXPECT_NE(error_of(cfg).find(">= 1"), std::string::npos);
  cfg.size = {8, 8, 8};
  cfg.collision.kind = CollisionKind::MRT;
  cfg.collision.mrt.s_q = 2.0;
  EXPECT_NE(error_of(cfg).find("s_q"), std::string::npos);
}

TEST(Config, CollisionNames) {
  EXPECT_EQ(collision_from_string("mrt"), CollisionKind::MRT);
  EXPECT_THROW(collision_from_string("cumulant"), std::invalid_argument);
}

TEST(Config, MemoryPerCell) {
  LatticeConfig cfg;
  EXPECT_EQ(Lattice<double>::bytes_per_cell(cfg), 200.0); // 19 + 3 force + 3 velocity doubles
  cfg.store_velocity = false;
  cfg.with_force = false;
  EXPECT_EQ(Lattice<float>::bytes_per_cell(cfg), 88.0); // 19 populations + 3 velocity floats
}
