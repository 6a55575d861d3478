#include "coupling/scenarios/benchmarks.hpp"

#include "coupling/errors.hpp"
#include "coupling/scenarios/box.hpp"
#include "coupling/scenarios/tank.hpp"
#include "coupling/step/stages.hpp"
#include "dense_box_case.hpp"
#include "lbm/memory_bandwidth.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <functional>
#include <omp.h>
#include <optional>

namespace lbmix::coupling {

namespace {

struct Timing {
  double step_s = 0, fluid_s = 0, ibm_s = 0, particles_s = 0;
  double fluid_only_s = 0; // one plain Lattice::step of the same lattice (no IB sampling)
  std::vector<std::pair<std::string, double>> stages;
  StepReport::IbParts ib;         // the IB forcing's parts, summed over the timed steps
  int prefetch_bytes[2] = {0, 0}; // the fluid step's software prefetch distance, even and odd time
  int tuning_steps = 0;           // steps after the warm-up that tuned it (prefetch_tuner.hpp)
};

// Times `steps` coupled steps after `warmup` ones and as many plain fluid steps of the same lattice
// (populations and force field as the coupled steps leave them), interleaved in blocks of a few
// steps each, so that a shared machine's slow and fast spells fall on both alike. The plain steps
// advance the fluid with the bodies held: the state afterwards is a benchmark's, not a simulation's.
Timing time_steps(SystemState& state, int warmup, int steps, std::ostream* log) {
  TimeStep step = make_coupled_step(state);
  for (int k = 0; k < warmup; ++k)
    step.advance(state);
  // A tuned prefetch distance (the default): the warm-up goes on until both parities have their
  // choice, so that the timed steps, coupled and plain, run at it.
  int tuning_steps = 0;
  if (const auto* tuner = state.fluid->prefetch_tuner())
    for (; tuner->tuning(); ++tuning_steps)
      step.advance(state);
  TimeStep& timed = step;
  // Timers from zero for the timed steps.
  std::vector<double> before;
  for (std::size_t k = 0; k < timed.timers().size(); ++k)
    before.push_back(timed.timers().seconds(k));
  const double f0 = timed.group_seconds("fluid"), i0 = timed.group_seconds("ibm"),
               p0 = timed.group_seconds("particles");
  using clock = std::chrono::steady_clock;
  double coupled_s = 0.0, fluid_s = 0.0;
  StepReport::IbParts ib;
  constexpr int block = 4; // even: the fluid-only steps keep the AA parity of the coupled ones
  for (int done = 0; done < steps;) {
    const int n = std::min(block, steps - done);
    const auto t0 = clock::now();
    for (int k = 0; k < n; ++k)
      ib += timed.advance(state).ib_parts;
    const auto t1 = clock::now();
    for (int k = 0; k < n; ++k)
      state.fluid->step();
    const auto t2 = clock::now();
    coupled_s += std::chrono::duration<double>(t1 - t0).count();
    fluid_s += std::chrono::duration<double>(t2 - t1).count();
    done += n;
  }
  Timing t;
  t.step_s = coupled_s / steps;
  t.fluid_only_s = fluid_s / steps;
  t.fluid_s = timed.group_seconds("fluid") - f0;
  t.ibm_s = timed.group_seconds("ibm") - i0;
  t.particles_s = timed.group_seconds("particles") - p0;
  t.ib = ib;
  t.prefetch_bytes[0] = state.fluid->prefetch_bytes_chosen(0);
  t.prefetch_bytes[1] = state.fluid->prefetch_bytes_chosen(1);
  t.tuning_steps = tuning_steps;
  for (std::size_t k = 0; k < timed.timers().size(); ++k)
    t.stages.emplace_back(timed.timers().name(k), timed.timers().seconds(k) - before[k]);
  if (log) {
    timed.timers().print(*log);
    *log << fmt::format("fluid only (the same lattice, {} plain steps interleaved with the coupled ones in "
                        "blocks of {}): {:.4f} ms per step\n",
                        steps, block, 1e3 * t.fluid_only_s);
    const double ms = 1e3 / steps;
    *log << fmt::format("ib_forcing by part (ms per step): other bodies {:.3f} (wall); the spheres' "
                        "(summed over the threads) waits {:.3f}, gather {:.3f}, pose {:.3f}, sweeps {:.3f}, "
                        "scatter {:.3f}\n",
                        ms * ib.other_bodies, ms * ib.sphere_wait, ms * ib.sphere_gather, ms * ib.sphere_pose,
                        ms * ib.sphere_sweeps, ms * ib.sphere_scatter);
  }
  return t;
}

} // namespace

std::vector<std::pair<std::string, double>> run_coupled_benchmark(const CoupledBenchmarkConfig& cfg) {
  if (cfg.steps < 1 || cfg.warmup < 0)
    throw InputError(
        fmt::format("--steps = {}, --warmup = {}; accepted: steps >= 1, warmup >= 0", cfg.steps, cfg.warmup));
  if (!cfg.tank.empty() && !cfg.case_file.empty())
    throw InputError("--case and --tank: give one of them");
  const int threads = cfg.threads > 0 ? cfg.threads : omp_get_max_threads();
  std::vector<std::pair<std::string, double>> out;
  // The state of the benchmarked case, built anew for each timing.
  std::function<SystemState()> make;
  std::string name;
  if (!cfg.tank.empty()) {
    const TankConfig tc = read_tank(cfg.tank, cfg.overrides);
    const TankGeometry g = tank_geometry(tc);
    if (cfg.log)
      print_tank_setup(*cfg.log, tc, g);
    name = "tank " + (tc.preset.empty() ? tc.source : tc.preset);
    make = [tc, g, log = cfg.log]() { return make_tank_state(tc, g, log).state; };
  } else {
    const CaseConfig c =
        cfg.case_file.empty()
            ? read_case_string(detail::dense_box_case, "dense_periodic_box (built in)", cfg.overrides)
            : read_case_file(cfg.case_file, cfg.overrides);
    name = cfg.case_file.empty() ? "dense_periodic_box" : cfg.case_file;
    make = [c, log = cfg.log]() {
      CaseConfig cc = c;
      complete_case(cc, log);
      return make_state(cc.suspension, cc.spheres);
    };
  }
  omp_set_num_threads(threads);
  std::optional<SystemState> first(make());
  const double cells = double(first->fluid->cells());
  const double spheres = double(first->spheres.size()), markers = double(first->markers.size());
  auto add = [&](const std::string& suffix, const Timing& t) {
    out.emplace_back("step_wall_s" + suffix, t.step_s);
    for (const auto& [name, sec] : t.stages)
      if (name != "fluid" && name != "ibm" && name != "particles") // (those are the groups' below)
        out.emplace_back(fmt::format("time_{}_s{}", name, suffix), sec);
    out.emplace_back("time_fluid_s" + suffix, t.fluid_s);
    out.emplace_back("time_ibm_s" + suffix, t.ibm_s);
    out.emplace_back("time_particles_s" + suffix, t.particles_s);
    out.emplace_back("time_fluid_only_s" + suffix, t.fluid_only_s * double(cfg.steps));
    // The IB forcing's parts over the timed steps: the other bodies' forcing (wall), the spheres'
    // parts in thread time (summed over the threads: divided by the threads, their share of the
    // stage's wall time when the threads are balanced).
    out.emplace_back("time_ib_other_bodies_s" + suffix, t.ib.other_bodies);
    out.emplace_back("thread_time_ib_sphere_wait_s" + suffix, t.ib.sphere_wait);
    out.emplace_back("thread_time_ib_sphere_gather_s" + suffix, t.ib.sphere_gather);
    out.emplace_back("thread_time_ib_sphere_pose_s" + suffix, t.ib.sphere_pose);
    out.emplace_back("thread_time_ib_sphere_sweeps_s" + suffix, t.ib.sphere_sweeps);
    out.emplace_back("thread_time_ib_sphere_scatter_s" + suffix, t.ib.sphere_scatter);
    // Everything the coupling adds to a step (sampling u* in the fluid step, the IB forcing, the
    // loads, the particles) over the fluid alone, and the whole step over the fluid alone.
    out.emplace_back("ibm_particles_over_fluid" + suffix, (t.step_s - t.fluid_only_s) / t.fluid_only_s);
    out.emplace_back("step_over_fluid_only" + suffix, t.step_s / t.fluid_only_s);
    out.emplace_back("mlups" + suffix, cells / t.step_s / 1e6);
    out.emplace_back("prefetch_bytes_even" + suffix, t.prefetch_bytes[0]);
    out.emplace_back("prefetch_bytes_odd" + suffix, t.prefetch_bytes[1]);
    out.emplace_back("prefetch_tuning_steps" + suffix, t.tuning_steps);
  };
  out.emplace_back("cells", cells);
  out.emplace_back("spheres", spheres);
  out.emplace_back("markers", markers);
  out.emplace_back("threads", double(threads));
  out.emplace_back("timed_steps", double(cfg.steps));
  if (cfg.log)
    *cfg.log << fmt::format("coupled step of {}, {} threads: {} warm-up + {} timed steps\n", name, threads,
                            cfg.warmup, cfg.steps);
  const Timing tn = time_steps(*first, cfg.warmup, cfg.steps, cfg.log);
  first.reset(); // one state at a time (the thread scan builds another)
  add("", tn);
  if (cfg.thread_scan) {
    if (threads == 1) {
      if (cfg.log)
        *cfg.log << "--thread-scan with 1 thread: nothing to compare (give --threads 2 or more)\n";
    } else {
      struct Restore { // the thread count again, whatever happens below
        int n;
        ~Restore() { omp_set_num_threads(n); }
      } restore{threads};
      omp_set_num_threads(1);
      if (cfg.log)
        *cfg.log << "the same at 1 thread:\n";
      SystemState again = make();
      const Timing t1 = time_steps(again, cfg.warmup, cfg.steps, cfg.log);
      add("_t1", t1);
      // What the machine itself gives from 1 to `threads` threads, measured beside the step in the
      // same run: arithmetic alone (a shared virtual machine's cores need not all run at full
      // speed at once) and the in-place stream of 19 arrays, the fluid step's lines.
      const double c1 = lbm::measure_compute_seconds();
      const double s1 = lbm::measure_update19(std::size_t(1) << 28, 4);
      omp_set_num_threads(threads);
      int team = threads;
      const double cn = lbm::measure_compute_seconds(20'000'000, 3, &team);
      const double sn = lbm::measure_update19(std::size_t(1) << 28, 4);
      const double step = t1.step_s / tn.step_s, compute = team * c1 / cn, stream = sn / s1;
      out.emplace_back("speedup_step", step);
      out.emplace_back("speedup_compute_reference", compute);
      out.emplace_back("speedup_stream_reference", stream);
      if (cfg.log)
        *cfg.log << fmt::format(
            "speed-up from 1 to {} threads: the step {:.2f}; the machine's references "
            "measured beside it: arithmetic alone {:.2f}, the in-place stream of 19 arrays {:.2f}\n",
            threads, step, compute, stream);
    }
  }
  return out;
}

} // namespace lbmix::coupling
