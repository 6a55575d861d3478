#include "lbm/lattice.hpp"

#include <cmath>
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

TEST(Config, PrefetchDistanceRange) {
  LatticeConfig cfg;
  cfg.prefetch_bytes = -64;
  EXPECT_NE(error_of(cfg).find("accepted: 0 (none) to 65536"), std::string::npos);
  cfg.prefetch_bytes = 65537;
  EXPECT_THROW(Lattice<double>{cfg}, std::invalid_argument);
  cfg.prefetch_bytes = -2;
  EXPECT_NE(error_of(cfg).find("or -1 (auto"), std::string::npos);
  cfg.prefetch_bytes = 0;
  EXPECT_EQ(error_of(cfg), "");
  cfg.prefetch_bytes = prefetch_auto;
  EXPECT_EQ(error_of(cfg), "");
  EXPECT_EQ(LatticeConfig{}.prefetch_bytes, prefetch_auto); // the default
}

// Prefetching changes where the step looks ahead, never what it computes: a fixed distance, none,
// and the tuned one (the default: every candidate in its rounds, then its choice) give the same bits.
TEST(Config, PrefetchKeepsTheBits) {
  LatticeConfig cfg;
  cfg.size = {37, 20, 9};
  cfg.boundaries.faces[ZMinus].type = cfg.boundaries.faces[ZPlus].type = FaceType::Wall;
  cfg.boundaries.faces[ZPlus].velocity = {0.02, 0.0, 0.0};
  LatticeConfig none = cfg, fixed = cfg;
  none.prefetch_bytes = 0;
  fixed.prefetch_bytes = 256;
  ASSERT_EQ(cfg.prefetch_bytes, prefetch_auto);
  Lattice<double> a(cfg), b(none), c(fixed);
  ASSERT_NE(a.prefetch_tuner(), nullptr);
  EXPECT_EQ(b.prefetch_tuner(), nullptr);
  EXPECT_EQ(c.prefetch_bytes(1), 256);
  for (auto* l : {&a, &b, &c}) {
    l->fill_force({1e-5, -2e-5, 0.0});
    l->initialise([](int x, int y, int z) {
      return Macroscopic<double>{1.0 + 0.001 * x, {0.01 * std::sin(0.3 * y), 0.0, 0.002 * z}};
    });
  }
  const int steps = PrefetchTuner::tuning_steps + 3;
  for (int s = 0; s < steps; ++s) {
    a.step();
    b.step();
    c.step();
  }
  EXPECT_FALSE(a.prefetch_tuner()->tuning(0));
  EXPECT_FALSE(a.prefetch_tuner()->tuning(1));
  for (int slot = 0; slot < d3q19::Q; ++slot)
    for (std::size_t i = 0; i < a.cells(); ++i) {
      ASSERT_EQ(a.storage(slot)[i], b.storage(slot)[i]);
      ASSERT_EQ(c.storage(slot)[i], b.storage(slot)[i]);
    }
}
