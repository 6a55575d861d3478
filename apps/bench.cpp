// `lbmix bench lbm|ibm|particles`: throughput of each library's kernels. Throughput is reported
// against what the machine's memory bandwidth allows, measured in the same run (README).
#include "lbm/benchmark.hpp"
#include "subcommands.hpp"

#include <fmt/format.h>
#include <iostream>
#include <map>
#include <stdexcept>

namespace lbmix::apps {

namespace {
struct LbmOptions {
  lbm::BenchmarkConfig cfg;
  std::string precision = "double";
  std::string collision = "trt";
  std::string json;
};
} // namespace

void register_bench(CLI::App& app, Action& action) {
  auto* bench = app.add_subcommand("bench", "Benchmarks of the fluid, immersed-boundary and particle kernels");
  bench->require_subcommand(1);

  static LbmOptions lbm_opt;
  auto* lb = bench->add_subcommand("lbm", "Lattice updates per second of a periodic D3Q19 box vs. the measured "
                                          "memory bandwidth (roofline)");
  lb->add_option("--size", lbm_opt.cfg.size, "Edge of the cubic box [cells]")->capture_default_str();
  lb->add_option("--steps", lbm_opt.cfg.steps, "Timed steps (rounded up to even)")->capture_default_str();
  lb->add_option("--precision", lbm_opt.precision, "Floating-point precision")
      ->check(CLI::IsMember({"double", "float", "both"}))
      ->capture_default_str();
  lb->add_option("--collision", lbm_opt.collision, "Collision operator")
      ->check(CLI::IsMember({"bgk", "trt", "mrt"}))
      ->capture_default_str();
  lb->add_option("--tau", lbm_opt.cfg.tau, "Relaxation time [lattice units], > 0.5")->capture_default_str();
  lb->add_option("--threads", lbm_opt.cfg.threads, "OpenMP threads (0: default)")->capture_default_str();
  lb->add_flag("--thread-scan", lbm_opt.cfg.thread_scan,
               "Also measure 1..threads-1 threads and report both speed-ups (MLUPS and bandwidth)");
  lb->add_flag("--force", lbm_opt.cfg.with_force, "Include the Guo force field in the update");
  lb->add_option("--json", lbm_opt.json, "Write the figures to this JSON file");
  lb->callback([&action] {
    action = [] {
      auto& o = lbm_opt;
      o.cfg.collision = lbm::collision_from_string(o.collision);
      o.cfg.precision = o.precision == "float"  ? lbm::BenchPrecision::Float
                        : o.precision == "both" ? lbm::BenchPrecision::Both
                                                : lbm::BenchPrecision::Double;
      o.cfg.log = &std::cout;
      const auto figures = lbm::run_benchmark(o.cfg);
      report_figures(fmt::format("lbmix bench lbm: {}^3, {}, {}", o.cfg.size, o.precision, o.collision), figures,
                     o.json, {{"benchmark", "lbm"}, {"precision", o.precision}, {"collision", o.collision}});
      return 0;
    };
  });
}

} // namespace lbmix::apps
