#include "coupling/scenarios/benchmarks.hpp"

#include "coupling/errors.hpp"
#include "coupling/scenarios/box.hpp"
#include "coupling/step/stages.hpp"
#include "dense_box_case.hpp"

#include <chrono>
#include <fmt/format.h>
#include <omp.h>

namespace lbmix::coupling {

namespace {

struct Timing {
  double step_s = 0, fluid_s = 0, ibm_s = 0, particles_s = 0;
  std::vector<std::pair<std::string, double>> stages;
};

Timing time_steps(const CaseConfig& c, int warmup, int steps, std::ostream* log) {
  CaseConfig cc = c;
  complete_case(cc, log);
  SystemState state = make_state(cc.suspension, cc.spheres);
  TimeStep step = make_coupled_step(state);
  for (int k = 0; k < warmup; ++k)
    step.advance(state);
  TimeStep& timed = step;
  // Timers from zero for the timed steps.
  std::vector<double> before;
  for (std::size_t k = 0; k < timed.timers().size(); ++k)
    before.push_back(timed.timers().seconds(k));
  const double f0 = timed.group_seconds("fluid"), i0 = timed.group_seconds("ibm"),
               p0 = timed.group_seconds("particles");
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < steps; ++k)
    timed.advance(state);
  Timing t;
  t.step_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / steps;
  t.fluid_s = timed.group_seconds("fluid") - f0;
  t.ibm_s = timed.group_seconds("ibm") - i0;
  t.particles_s = timed.group_seconds("particles") - p0;
  for (std::size_t k = 0; k < timed.timers().size(); ++k)
    t.stages.emplace_back(timed.timers().name(k), timed.timers().seconds(k) - before[k]);
  if (log)
    timed.timers().print(*log);
  return t;
}

} // namespace

std::vector<std::pair<std::string, double>> run_coupled_benchmark(const CoupledBenchmarkConfig& cfg) {
  if (cfg.steps < 1 || cfg.warmup < 0)
    throw InputError(
        fmt::format("--steps = {}, --warmup = {}; accepted: steps >= 1, warmup >= 0", cfg.steps, cfg.warmup));
  const CaseConfig c =
      cfg.case_file.empty()
          ? read_case_string(detail::dense_box_case, "dense_periodic_box (built in)", cfg.overrides)
          : read_case_file(cfg.case_file, cfg.overrides);
  const int threads = cfg.threads > 0 ? cfg.threads : omp_get_max_threads();
  std::vector<std::pair<std::string, double>> out;
  const double cells =
      double(c.suspension.lattice.size[0]) * c.suspension.lattice.size[1] * c.suspension.lattice.size[2];
  auto add = [&](const std::string& suffix, const Timing& t) {
    out.emplace_back("step_wall_s" + suffix, t.step_s);
    for (const auto& [name, sec] : t.stages)
      if (name != "fluid" && name != "ibm" && name != "particles") // (those are the groups' below)
        out.emplace_back(fmt::format("time_{}_s{}", name, suffix), sec);
    out.emplace_back("time_fluid_s" + suffix, t.fluid_s);
    out.emplace_back("time_ibm_s" + suffix, t.ibm_s);
    out.emplace_back("time_particles_s" + suffix, t.particles_s);
    out.emplace_back("ibm_particles_over_fluid" + suffix, (t.ibm_s + t.particles_s) / t.fluid_s);
    out.emplace_back("mlups" + suffix, cells / t.step_s / 1e6);
  };
  out.emplace_back("cells", cells);
  out.emplace_back("spheres", double(c.spheres.size()));
  out.emplace_back("threads", double(threads));
  out.emplace_back("timed_steps", double(cfg.steps));
  omp_set_num_threads(threads);
  if (cfg.log)
    *cfg.log << fmt::format("coupled step, {} threads: {} warm-up + {} timed steps\n", threads, cfg.warmup,
                            cfg.steps);
  const Timing tn = time_steps(c, cfg.warmup, cfg.steps, cfg.log);
  add("", tn);
  if (cfg.thread_scan) {
    if (threads == 1) {
      if (cfg.log)
        *cfg.log << "--thread-scan with 1 thread: nothing to compare (give --threads 2 or more)\n";
    } else {
      omp_set_num_threads(1);
      if (cfg.log)
        *cfg.log << "the same at 1 thread:\n";
      const Timing t1 = time_steps(c, cfg.warmup, cfg.steps, cfg.log);
      omp_set_num_threads(threads);
      add("_t1", t1);
      out.emplace_back("speedup_step", t1.step_s / tn.step_s);
    }
  }
  return out;
}

} // namespace lbmix::coupling
