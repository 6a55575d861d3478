// The bench's figures exist, in order, and are sane on a tiny run (no timing is checked).
#include "ibm/benchmark.hpp"
#include "ibm/sphere_surface.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace li = lbmix::ibm;

TEST(Benchmark, ReportsTheGlobalAndTheBlockFigures) {
  li::BenchmarkConfig cfg;
  cfg.n = 24;
  cfg.spheres = 3;
  cfg.radius = 3.0;
  cfg.repeats = 1;
  cfg.double_precision = true;
  const auto figs = li::run_benchmark(cfg);
  std::vector<std::string> keys;
  for (const auto& [k, v] : figs) {
    keys.push_back(k);
    EXPECT_TRUE(std::isfinite(v)) << k;
  }
  const std::vector<std::string> want{"threads",
                                      "markers_per_sphere",
                                      "markers_total",
                                      "pose_markers_per_s",
                                      "plan_markers_per_s",
                                      "interp_markers_per_s",
                                      "spread_markers_per_s",
                                      "forcing_iteration_markers_per_s",
                                      "loads_markers_per_s",
                                      "block_pose_ns_per_marker",
                                      "block_stencil_ns_per_marker",
                                      "block_interp_ns_per_marker",
                                      "block_spread_ns_per_marker",
                                      "block_forcing_ns_per_marker",
                                      "block_gather_ns_per_node",
                                      "block_scatter_ns_per_node",
                                      "block_nodes_per_sphere",
                                      "sphere_forcing_markers_per_s",
                                      "base_case_markers",
                                      "base_case_ib_step_s"};
  ASSERT_EQ(keys, want);
  auto fig = [&](const std::string& k) {
    for (const auto& [key, v] : figs)
      if (key == k)
        return v;
    return -1.0;
  };
  const double per_sphere = li::sphere_marker_count(3.0, cfg.spacing);
  EXPECT_EQ(fig("markers_per_sphere"), per_sphere);
  EXPECT_EQ(fig("markers_total"), 3 * per_sphere);
  EXPECT_EQ(fig("base_case_markers"), cfg.base_case_spheres * per_sphere);
  EXPECT_GT(fig("block_forcing_ns_per_marker"), 0.0);
  EXPECT_GT(fig("sphere_forcing_markers_per_s"), 0.0);
  EXPECT_GT(fig("base_case_ib_step_s"), 0.0);
  // The support: the marker sphere with the kernel's cube around it, at most its box (2 x 5.5 + 1
  // nodes wide for radius 3, Roma3) and at least the ball of radius 3 + 1.5.
  const double nodes = fig("block_nodes_per_sphere");
  EXPECT_LE(nodes, 13.0 * 13.0 * 13.0);
  EXPECT_GE(nodes, 4.0 / 3.0 * M_PI * std::pow(3.0 + 1.5, 3) * 0.9);
}

TEST(Benchmark, RejectsAGridNarrowerThanASupportBox) {
  li::BenchmarkConfig cfg;
  cfg.n = 16; // a radius of 5.549 needs 19
  try {
    li::run_benchmark(cfg);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--size = 16"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("19"), std::string::npos) << e.what();
  }
}
