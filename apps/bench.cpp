// `lbmix bench lbm|ibm|particles`: throughput of each library's kernels. Throughput is reported
// against what the machine's memory bandwidth allows, measured in the same run (README).
#include "coupling/errors.hpp"
#include "coupling/scenarios/benchmarks.hpp"
#include "coupling/step/system_state.hpp"
#include "subcommands.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <iostream>
#include <map>
#include <omp.h>
#include <stdexcept>
#include <string>

namespace lbmix::apps {

namespace {
struct LbmOptions {
  lbm::BenchmarkConfig cfg;
  std::string precision = "double";
  std::string collision = "trt";
  std::string prefetch = "auto";
  std::string json;
};
struct IbmOptions {
  ibm::BenchmarkConfig cfg;
  std::string kernel = "roma3";
  std::string precision = "double";
  int threads = 0;
  std::string json;
};
struct CoupledOptions {
  coupling::CoupledBenchmarkConfig cfg;
  std::string json;
};
struct ParticleOptions {
  particles::BenchmarkConfig cfg;
  std::vector<int> spheres;
  int threads = 0;
  std::string json;
};
} // namespace

void register_bench(CLI::App& app, Action& action) {
  auto* bench =
      app.add_subcommand("bench", "Benchmarks of the fluid, immersed-boundary and particle kernels");
  bench->require_subcommand(1);

  static LbmOptions lbm_opt;
  auto* lb =
      bench->add_subcommand("lbm", "Lattice updates per second of a periodic D3Q19 box vs. the measured "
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
  lb->add_option(
        "--prefetch-bytes", lbm_opt.prefetch,
        fmt::format("Software prefetch distance of the step [bytes], 0 (none) to {}, or auto (chosen "
                    "per step parity from the lattice's own timed steps). The same lattice without "
                    "it is timed too",
                    lbm::max_prefetch_bytes))
      ->capture_default_str();
  lb->add_flag(
      "--prefetch-scan", lbm_opt.cfg.prefetch_scan,
      "Also time a lattice at each candidate prefetch distance and a tuned one, stepped in turn one "
      "step each (prefetch_scan_*: median MLUPS of even and odd steps, the tuned over the best fixed)");
  lb->add_option("--json", lbm_opt.json, "Write the figures to this JSON file");
  lb->callback([&action] {
    action = [] {
      auto& o = lbm_opt;
      check_json_path(o.json);
      o.cfg.collision = lbm::collision_from_string(o.collision);
      if (o.prefetch == "auto")
        o.cfg.prefetch_bytes = lbm::prefetch_auto;
      else {
        std::size_t used = 0;
        long long v = -2;
        try {
          v = std::stoll(o.prefetch, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used != o.prefetch.size() || o.prefetch.empty() || v < 0 || v > lbm::max_prefetch_bytes)
          throw coupling::InputError(
              fmt::format("--prefetch-bytes {}: accepted: auto, or 0 (none) to {} bytes", o.prefetch,
                          lbm::max_prefetch_bytes));
        o.cfg.prefetch_bytes = int(v);
      }
      o.cfg.precision = o.precision == "float"  ? lbm::BenchPrecision::Float
                        : o.precision == "both" ? lbm::BenchPrecision::Both
                                                : lbm::BenchPrecision::Double;
      {
        // The lattice's arrays (populations, velocity and force, at the widest precision asked),
        // against the memory this machine has: a --size 1024 ended in std::bad_alloc (exit 1).
        // (--prefetch-scan: a lattice per candidate and a tuned one at once)
        const double need = lbm::benchmark_memory_bytes(o.cfg), have = coupling::available_memory_bytes();
        const double per_cell = need / std::pow(double(o.cfg.size), 3.0);
        if (need > 0.9 * have)
          throw coupling::InputError(fmt::format(
              "--size {}: the {} about {:.1f} GB, more than 90 % of the {:.1f} GB available; "
              "accepted here: --size up to {}",
              o.cfg.size, o.cfg.prefetch_scan ? "lattices of the prefetch scan need" : "lattice needs",
              need / 1e9, have / 1e9, int(std::cbrt(0.9 * have / per_cell))));
      }
      o.cfg.log = &std::cout;
      const int threads = o.cfg.threads > 0 ? o.cfg.threads : omp_get_max_threads();
      if (o.cfg.thread_scan && threads == 1)
        fmt::print("--thread-scan with 1 thread available: measured 1 thread only, no speed-up to report "
                   "(give --threads 2 or more, or set OMP_NUM_THREADS)\n");
      auto figures = lbm::run_benchmark(o.cfg);
      if (o.cfg.thread_scan)
        figures.emplace_back("thread_scan_points", double(threads));
      report_figures(fmt::format("lbmix bench lbm: {}^3, {}, {}", o.cfg.size, o.precision, o.collision),
                     figures, o.json,
                     {{"benchmark", "lbm"}, {"precision", o.precision}, {"collision", o.collision}});
      return 0;
    };
  });

  static IbmOptions ibm_opt;
  auto* ib =
      bench->add_subcommand("ibm", "The IB kernels: the global transfer onto the grid and the spheres' "
                                   "forcing on dense blocks as the coupled step runs it, split into its "
                                   "parts (spheres of the base case's marker radius, markers 0.7 apart)");
  ib->add_option("--size", ibm_opt.cfg.n, "Edge of the periodic grid [nodes]")->capture_default_str();
  ib->add_option("--spheres", ibm_opt.cfg.spheres, "Number of spheres placed at random")
      ->capture_default_str();
  ib->add_option("--radius", ibm_opt.cfg.radius,
                 "Radius of the marker spheres [grid spacings] (the input radius a_g; 5.549 is a = 6's)")
      ->capture_default_str();
  ib->add_option("--marker-spacing", ibm_opt.cfg.spacing, "Marker spacing [grid spacings]")
      ->capture_default_str();
  ib->add_option("--kernel", ibm_opt.kernel, "Delta kernel")
      ->check(CLI::IsMember({"roma3", "peskin4", "cosine4", "linear2"}))
      ->capture_default_str();
  ib->add_option("--precision", ibm_opt.precision, "Grid precision")
      ->check(CLI::IsMember({"double", "float"}))
      ->capture_default_str();
  ib->add_option("--repeats", ibm_opt.cfg.repeats, "Timed repetitions (best kept)")->capture_default_str();
  ib->add_option("--iterations", ibm_opt.cfg.base_case_iterations,
                 "Forcing sweeps of the spheres' forcing and the base-case estimate")
      ->capture_default_str();
  ib->add_option("--threads", ibm_opt.threads, "OpenMP threads (0: default)")->capture_default_str();
  ib->add_option("--json", ibm_opt.json, "Write the figures to this JSON file");
  ib->callback([&action] {
    action = [] {
      auto& o = ibm_opt;
      check_json_path(o.json);
      apply_threads(o.threads);
      o.cfg.kernel = ibm::parse_kernel(o.kernel);
      o.cfg.double_precision = o.precision == "double";
      o.cfg.log = &std::cout;
      const auto figures = ibm::run_benchmark(o.cfg);
      report_figures(fmt::format("lbmix bench ibm: {}^3, {} spheres, {}", o.cfg.n, o.cfg.spheres, o.kernel),
                     figures, o.json,
                     {{"benchmark", "ibm"}, {"kernel", o.kernel}, {"precision", o.precision}});
      return 0;
    };
  });

  static CoupledOptions cpl_opt;
  auto* cp =
      bench->add_subcommand("coupled", "The coupled step (fluid + IB + particles) of a run case, per stage "
                                       "(default: the dense periodic box, 96^3, 81 spheres of a = 6)");
  cp->add_option("--case", cpl_opt.cfg.case_file,
                 "A `lbmix run` case file (default: the built-in dense box)");
  cp->add_option("--tank", cpl_opt.cfg.tank,
                 "A tank preset (base, demo, ...) or tank case file instead: its bed and impeller");
  cp->add_option("--set", cpl_opt.cfg.overrides, "Override a case key, KEY=VALUE; repeatable")
      ->allow_extra_args(false);
  cp->add_option("--steps", cpl_opt.cfg.steps, "Timed steps")->capture_default_str();
  cp->add_option("--warmup", cpl_opt.cfg.warmup, "Untimed steps first")->capture_default_str();
  cp->add_option("--threads", cpl_opt.cfg.threads, "OpenMP threads (0: default)")->capture_default_str();
  cp->add_flag("--thread-scan", cpl_opt.cfg.thread_scan,
               "Also time 1 thread (interleaved with the N-thread steps) and report the speed-up");
  cp->add_option("--json", cpl_opt.json, "Write the figures to this JSON file");
  cp->callback([&action] {
    action = [] {
      auto& o = cpl_opt;
      check_json_path(o.json);
      apply_threads(o.cfg.threads);
      o.cfg.log = &std::cout;
      const auto figures = coupling::run_coupled_benchmark(o.cfg);
      report_figures("lbmix bench coupled", figures, o.json,
                     {{"benchmark", "coupled"},
                      {"case", !o.cfg.tank.empty()       ? "tank " + o.cfg.tank
                               : o.cfg.case_file.empty() ? std::string("dense_periodic_box")
                                                         : o.cfg.case_file}});
      return 0;
    };
  });

  static ParticleOptions par_opt;
  auto* pa =
      bench->add_subcommand("particles", "Granular gas (e = 1, mu = 0): collisions per second, energy drift, "
                                         "overlap, cost per step for several sizes");
  pa->add_option("--spheres", par_opt.spheres, "Sphere counts (default: 1000 3600 10000)");
  pa->add_option("--steps", par_opt.cfg.steps, "Steps per size")->capture_default_str();
  pa->add_option("--packing-fraction", par_opt.cfg.packing_fraction, "Solid volume fraction of the gas")
      ->capture_default_str();
  pa->add_option("--seed", par_opt.cfg.seed, "Random seed")->capture_default_str();
  pa->add_option(
        "--threads", par_opt.threads,
        "OpenMP threads (0: default; the event scheme itself is serial, the neighbour search is not)")
      ->capture_default_str();
  pa->add_option("--json", par_opt.json, "Write the figures to this JSON file");
  pa->callback([&action] {
    action = [] {
      auto& o = par_opt;
      check_json_path(o.json);
      apply_threads(o.threads);
      if (!o.spheres.empty())
        o.cfg.spheres = o.spheres;
      for (int n : o.cfg.spheres)
        if (n < 2 || n > 1000000)
          throw std::invalid_argument(fmt::format("--spheres {}; accepted: 2 to 1000000", n));
      // The gas fills a walled cube of n spheres of radius 1 at the packing fraction; random
      // placement jams near 0.38, less in a small box (its walls keep the centres a radius in).
      if (!(o.cfg.packing_fraction >= 1e-3 && o.cfg.packing_fraction <= 0.35))
        throw coupling::InputError(
            fmt::format("--packing-fraction = {}; accepted: [0.001, 0.35]", o.cfg.packing_fraction));
      if (o.cfg.steps < 1)
        throw coupling::InputError(fmt::format("--steps = {}; accepted: >= 1", o.cfg.steps));
      o.cfg.log = &std::cout;
      std::vector<std::pair<std::string, double>> figures;
      try {
        figures = particles::run_benchmark(o.cfg);
      } catch (const particles::PlacementError& e) {
        throw coupling::InputError(fmt::format(
            "--spheres {} at --packing-fraction {}: the random placement found no room ({}); the walls "
            "keep the centres one radius in, which a small box feels most: give more spheres or a "
            "lower packing fraction",
            fmt::join(o.cfg.spheres, " "), o.cfg.packing_fraction, e.what()));
      }
      report_figures("lbmix bench particles: granular gas, e = 1, mu = 0", figures, o.json,
                     {{"benchmark", "particles"}});
      return 0;
    };
  });
}

} // namespace lbmix::apps
