// The bench's figures exist, in order, and are sane on a tiny run (no timing is checked).
#include "particles/benchmark.hpp"

#include <gtest/gtest.h>

namespace lp = lbmix::particles;

TEST(Benchmark, ReportsTheFiguresForEachSize) {
  lp::BenchmarkConfig cfg;
  cfg.spheres = {200, 400};
  cfg.steps = 20;
  const auto figs = lp::run_benchmark(cfg);
  std::vector<std::string> keys;
  for (const auto& [k, v] : figs)
    keys.push_back(k);
  const std::vector<std::string> want{"step_wall_s_n200",
                                      "collisions_per_s_n200",
                                      "collisions_n200",
                                      "energy_rel_drift_n200",
                                      "max_overlap_over_radius_n200",
                                      "step_wall_s_n400",
                                      "collisions_per_s_n400",
                                      "collisions_n400",
                                      "energy_rel_drift_n400",
                                      "max_overlap_over_radius_n400",
                                      "collisions_per_s",
                                      "energy_rel_drift",
                                      "max_overlap_over_radius",
                                      "step_cost_exponent"};
  EXPECT_EQ(keys, want);
  for (const auto& [k, v] : figs) {
    if (k.starts_with("energy_rel_drift")) {
      EXPECT_LT(v, 1e-12) << k; // e = 1, mu = 0: round-off over a few thousand collisions
    }
    if (k.starts_with("max_overlap")) {
      EXPECT_LT(v, 1e-10) << k; // as in the gas test
    }
    if (k.starts_with("collisions_n")) {
      EXPECT_GT(v, 100.0) << k; // 20 steps of a dense gas: a few thousand expected
    }
  }
}
