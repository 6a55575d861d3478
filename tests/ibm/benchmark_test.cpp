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
  // The support: the marker sphere with the kernel's cube around it, cells within 3 + 1.5 of the
  // centre along each axis (at most 10 a row: not the whole box, 12 or 13 nodes wide), and at least
  // the ball of radius 3 + 1.5 (its volume, less 10 % for the lattice's rounding).
  const double nodes = fig("block_nodes_per_sphere");
  EXPECT_LE(nodes, 10.0 * 10.0 * 10.0);
  EXPECT_GE(nodes, 4.0 / 3.0 * M_PI * std::pow(3.0 + 1.5, 3) * 0.9);
}

TEST(Benchmark, RunsAtTheSmallestGridItAccepts) {
  // A support box is 2 (a_g + 2.5) + 3 = 19.1 nodes at most for the default radius: the smallest
  // grid is 20, where boxes come within a node of wrapping a whole axis (run under the sanitizers
  // this catches a stencil or a run outside its block).
  for (unsigned seed = 1; seed <= 6; ++seed) {
    li::BenchmarkConfig cfg;
    cfg.n = 20;
    cfg.spheres = 2;
    cfg.repeats = 1;
    cfg.seed = seed;
    cfg.double_precision = true;
    const auto figs = li::run_benchmark(cfg);
    EXPECT_FALSE(figs.empty());
  }
}

TEST(Benchmark, RejectsBadOptionsByName) {
  auto message = [](li::BenchmarkConfig cfg) {
    try {
      li::run_benchmark(cfg);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  li::BenchmarkConfig narrow;
  narrow.n = 19; // a radius of 5.549 needs 20
  EXPECT_NE(message(narrow).find("--radius = 5.549; accepted: > 0 and < 5"), std::string::npos)
      << message(narrow);
  li::BenchmarkConfig crowded;
  crowded.n = 20;
  crowded.spheres = 5;
  EXPECT_NE(message(crowded).find("--spheres = 5; accepted: 1 to 3"), std::string::npos) << message(crowded);
  li::BenchmarkConfig dense_markers;
  dense_markers.spacing = 1e-4;
  EXPECT_NE(message(dense_markers).find("--marker-spacing = 0.0001"), std::string::npos)
      << message(dense_markers);
  li::BenchmarkConfig huge;
  huge.n = 5000;
  EXPECT_NE(message(huge).find("--size = 5000; accepted: 8 to 512"), std::string::npos) << message(huge);
  li::BenchmarkConfig no_repeats;
  no_repeats.repeats = 0;
  EXPECT_NE(message(no_repeats).find("--repeats = 0; accepted: >= 1"), std::string::npos)
      << message(no_repeats);
}
