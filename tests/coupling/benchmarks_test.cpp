// `lbmix bench coupled` (run_coupled_benchmark): the figures it promises, from a small case, and
// its refusals. Timings themselves are not tested (benchmarks, not timed tests).
#include "coupling/errors.hpp"
#include "coupling/scenarios/benchmarks.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace lbmix::coupling {
namespace {

std::filesystem::path small_case() {
  const auto path = std::filesystem::temp_directory_path() / "lbmix_bench_coupled_small.toml";
  std::ofstream(path) << R"([domain]
size = [24, 24, 24]

[fluid]
nu = 0.01

[particles]
gravity = [0.0, 0.0, -1e-6]

[[spheres]]
position = [8.0, 8.0, 8.0]
radius = 3.0
input_radius = 2.6
density = 2.5

[[spheres]]
position = [16.5, 15.0, 16.0]
radius = 3.0
input_radius = 2.6
density = 2.5
)";
  return path;
}

TEST(BenchCoupled, ReportsStagesFluidAloneAndRatios) {
  CoupledBenchmarkConfig cfg;
  cfg.case_file = small_case().string();
  cfg.warmup = 1;
  cfg.steps = 5; // not a multiple of the interleaving block
  cfg.threads = 1;
  const auto figures = run_coupled_benchmark(cfg);
  std::map<std::string, double> f(figures.begin(), figures.end());
  for (const char* k : {"cells",
                        "spheres",
                        "markers",
                        "threads",
                        "timed_steps",
                        "step_wall_s",
                        "time_fluid_s",
                        "time_ibm_s",
                        "time_particles_s",
                        "time_fluid_only_s",
                        "time_ib_forcing_s",
                        "ibm_particles_over_fluid",
                        "step_over_fluid_only",
                        "mlups",
                        "time_ib_other_bodies_s",
                        "thread_time_ib_sphere_wait_s",
                        "thread_time_ib_sphere_gather_s",
                        "thread_time_ib_sphere_pose_s",
                        "thread_time_ib_sphere_sweeps_s",
                        "thread_time_ib_sphere_scatter_s"})
    ASSERT_TRUE(f.count(k)) << k;
  // The IB forcing's parts: the two spheres' sweeps take time, the case has no other body, and on
  // one thread the parts fit in the stage's time.
  EXPECT_GT(f["thread_time_ib_sphere_sweeps_s"], 0.0);
  EXPECT_EQ(f["time_ib_other_bodies_s"], 0.0);
  EXPECT_LE(f["thread_time_ib_sphere_wait_s"] + f["thread_time_ib_sphere_gather_s"] +
                f["thread_time_ib_sphere_pose_s"] + f["thread_time_ib_sphere_sweeps_s"] +
                f["thread_time_ib_sphere_scatter_s"],
            f["time_ib_forcing_s"]);
  EXPECT_EQ(f["cells"], 24.0 * 24 * 24);
  EXPECT_EQ(f["spheres"], 2.0);
  EXPECT_GT(f["markers"], 100.0);
  EXPECT_EQ(f["timed_steps"], 5.0);
  EXPECT_GT(f["time_fluid_only_s"], 0.0);
  // The two ratios are one figure seen two ways: (step - fluid)/fluid and step/fluid.
  EXPECT_NEAR(f["step_over_fluid_only"] - f["ibm_particles_over_fluid"], 1.0, 1e-12);
  EXPECT_NEAR(f["step_over_fluid_only"], f["step_wall_s"] * 5.0 / f["time_fluid_only_s"], 1e-9);
}

// The thread scan's speed-up and, beside it, the machine's own references (their values are not
// tested: benchmarks measure speed).
TEST(BenchCoupled, ThreadScanReportsTheMachinesReferences) {
  CoupledBenchmarkConfig cfg;
  cfg.case_file = small_case().string();
  cfg.warmup = 1;
  cfg.steps = 2;
  cfg.threads = 2;
  cfg.thread_scan = true;
  const auto figures = run_coupled_benchmark(cfg);
  std::map<std::string, double> f(figures.begin(), figures.end());
  for (const char* k :
       {"speedup_step", "speedup_compute_reference", "speedup_stream_reference", "step_wall_s_t1"}) {
    ASSERT_TRUE(f.count(k)) << k;
    EXPECT_GT(f[k], 0.0) << k;
  }
  // The two counts' steps run interleaved on one state; each count's stage times are those of its
  // own steps: inside their wall time (a mix of the two would put the 1-thread stages into the
  // 2-thread figures).
  for (const std::string suffix : {"", "_t1"}) {
    const double groups =
        f["time_fluid_s" + suffix] + f["time_ibm_s" + suffix] + f["time_particles_s" + suffix];
    EXPECT_GT(f["time_fluid_s" + suffix], 0.0) << suffix;
    EXPECT_LE(groups, f["step_wall_s" + suffix] * 2.0 * (1.0 + 1e-9)) << suffix;
    EXPECT_NEAR(f["step_over_fluid_only" + suffix],
                f["step_wall_s" + suffix] * 2.0 / f["time_fluid_only_s" + suffix], 1e-9)
        << suffix;
  }
  EXPECT_NEAR(f["speedup_step"], f["step_wall_s_t1"] / f["step_wall_s"], 1e-12);
}

TEST(BenchCoupled, RefusesCaseAndTankTogetherAndBadCounts) {
  CoupledBenchmarkConfig cfg;
  cfg.case_file = small_case().string();
  cfg.tank = "demo";
  EXPECT_THROW(run_coupled_benchmark(cfg), InputError);
  cfg.tank.clear();
  cfg.steps = 0;
  EXPECT_THROW(run_coupled_benchmark(cfg), InputError);
}

} // namespace
} // namespace lbmix::coupling
