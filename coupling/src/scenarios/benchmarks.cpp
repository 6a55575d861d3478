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
// steps each, so that a shared machine's slow and fast spells fall on both alike. With several
// thread counts (the thread scan) each block runs at each of them in turn on the same state (a step
// gives the same bits for any thread count), so that the spells fall on every count alike too; one
// Timing per count, in their order. The warm-up runs at the first count. The plain steps advance the
// fluid with the bodies held: the state afterwards is a benchmark's, not a simulation's.
std::vector<Timing> time_steps(SystemState& state, int warmup, int steps, std::ostream* log,
                               const std::vector<int>& thread_counts) {
  omp_set_num_threads(thread_counts.front());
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
  using clock = std::chrono::steady_clock;
  const std::size_t counts = thread_counts.size(), n_stages = timed.timers().size();
  struct Sums {
    double coupled_s = 0.0, fluid_s = 0.0, fluid_group = 0.0, ibm_group = 0.0, particles_group = 0.0;
    std::vector<double> stages;
    StepReport::IbParts ib;
  };
  std::vector<Sums> sums(counts);
  for (auto& x : sums)
    x.stages.assign(n_stages, 0.0);
  constexpr int block = 4; // even: the fluid-only steps keep the AA parity of the coupled ones
  for (int done = 0; done < steps;) {
    const int n = std::min(block, steps - done);
    for (std::size_t c = 0; c < counts; ++c) {
      omp_set_num_threads(thread_counts[c]);
      Sums& x = sums[c];
      // The stage timers' deltas over this count's coupled steps: minus before, plus after.
      auto timers = [&](double sign) {
        for (std::size_t k = 0; k < n_stages; ++k)
          x.stages[k] += sign * timed.timers().seconds(k);
        x.fluid_group += sign * timed.group_seconds("fluid");
        x.ibm_group += sign * timed.group_seconds("ibm");
        x.particles_group += sign * timed.group_seconds("particles");
      };
      timers(-1.0);
      const auto t0 = clock::now();
      for (int k = 0; k < n; ++k)
        x.ib += timed.advance(state).ib_parts;
      const auto t1 = clock::now();
      timers(1.0);
      for (int k = 0; k < n; ++k)
        state.fluid->step();
      const auto t2 = clock::now();
      x.coupled_s += std::chrono::duration<double>(t1 - t0).count();
      x.fluid_s += std::chrono::duration<double>(t2 - t1).count();
    }
    done += n;
  }
  omp_set_num_threads(thread_counts.front());
  std::vector<Timing> out(counts);
  for (std::size_t c = 0; c < counts; ++c) {
    const Sums& x = sums[c];
    Timing& t = out[c];
    t.step_s = x.coupled_s / steps;
    t.fluid_only_s = x.fluid_s / steps;
    t.fluid_s = x.fluid_group;
    t.ibm_s = x.ibm_group;
    t.particles_s = x.particles_group;
    t.ib = x.ib;
    t.prefetch_bytes[0] = state.fluid->prefetch_bytes_chosen(0);
    t.prefetch_bytes[1] = state.fluid->prefetch_bytes_chosen(1);
    t.tuning_steps = tuning_steps;
    for (std::size_t k = 0; k < n_stages; ++k)
      t.stages.emplace_back(timed.timers().name(k), x.stages[k]);
    if (log) {
      *log << fmt::format("{} thread(s), the timed steps:\n", thread_counts[c]);
      for (const auto& [name, sec] : t.stages)
        *log << fmt::format("  {:<16} {:.4f} ms per step\n", name, 1e3 * sec / steps);
      *log << fmt::format("fluid only (the same lattice, {} plain steps interleaved with the coupled ones in "
                          "blocks of {}): {:.4f} ms per step\n",
                          steps, block, 1e3 * t.fluid_only_s);
      const double ms = 1e3 / steps;
      *log << fmt::format(
          "ib_forcing by part (ms per step): other bodies {:.3f} (wall); the spheres' "
          "(summed over the threads) waits {:.3f}, gather {:.3f}, pose {:.3f}, sweeps {:.3f}, "
          "scatter {:.3f}\n",
          ms * t.ib.other_bodies, ms * t.ib.sphere_wait, ms * t.ib.sphere_gather, ms * t.ib.sphere_pose,
          ms * t.ib.sphere_sweeps, ms * t.ib.sphere_scatter);
    }
  }
  return out;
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
  struct Restore { // `threads` again on the way out, whatever happens below
    int n;
    ~Restore() { omp_set_num_threads(n); }
  } restore{threads};
  // The benchmarked case's state, built at the benchmark's thread count (its arrays' first touch);
  // the thread scan times the same state at 1 thread too (time_steps).
  omp_set_num_threads(threads);
  std::optional<SystemState> first;
  std::string name;
  if (!cfg.tank.empty()) {
    const TankConfig tc = read_tank(cfg.tank, cfg.overrides);
    const TankGeometry g = tank_geometry(tc);
    if (cfg.log)
      print_tank_setup(*cfg.log, tc, g);
    name = "tank " + (tc.preset.empty() ? tc.source : tc.preset);
    first.emplace(make_tank_state(tc, g, cfg.log).state);
  } else {
    CaseConfig c = cfg.case_file.empty() ? read_case_string(detail::dense_box_case,
                                                            "dense_periodic_box (built in)", cfg.overrides)
                                         : read_case_file(cfg.case_file, cfg.overrides);
    name = cfg.case_file.empty() ? "dense_periodic_box" : cfg.case_file;
    complete_case(c, cfg.log);
    first.emplace(make_state(c.suspension, c.spheres));
  }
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
  // With the thread scan, the same steps at 1 thread interleaved with them (time_steps).
  const bool scan = cfg.thread_scan && threads > 1;
  if (cfg.thread_scan && !scan && cfg.log)
    *cfg.log << "--thread-scan with 1 thread: nothing to compare (give --threads 2 or more)\n";
  const std::vector<Timing> timings =
      time_steps(*first, cfg.warmup, cfg.steps, cfg.log,
                 scan ? std::vector<int>{threads, 1} : std::vector<int>{threads});
  first.reset(); // its memory back before the machine's references below allocate theirs
  const Timing& tn = timings.front();
  add("", tn);
  if (scan) {
    const Timing& t1 = timings.back();
    add("_t1", t1);
    omp_set_num_threads(1);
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
  return out;
}

} // namespace lbmix::coupling
