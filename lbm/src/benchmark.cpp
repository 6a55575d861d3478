#include "lbm/benchmark.hpp"

#include "lbm/aligned_buffer.hpp"
#include "lbm/lattice.hpp"
#include "lbm/memory_bandwidth.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <limits>
#include <memory>
#include <omp.h>
#include <ostream>
#include <stdexcept>

namespace lbmix::lbm {

namespace {

struct Measured {
  double mlups;      // best block
  double mlups_mean; // all blocks
  double seconds;
  double bytes_per_cell_storage;
  double huge_page_fraction;       // of the lattice's arrays in transparent huge pages (aligned_buffer.hpp)
  int prefetch_even, prefetch_odd; // the distances the timed steps took (bytes)
};

LatticeConfig bench_config(const BenchmarkConfig& cfg, int prefetch_bytes) {
  LatticeConfig lc;
  lc.prefetch_bytes = prefetch_bytes;
  lc.size = {cfg.size, cfg.size, cfg.size};
  lc.boundaries = Boundaries::all_periodic();
  lc.collision.kind = cfg.collision;
  lc.collision.tau = cfg.tau;
  lc.with_force = cfg.with_force;
  lc.store_velocity = false;
  return lc;
}

// A smooth, non-trivial flow (Taylor-Green cells) so the arithmetic is representative.
template <class Real>
void bench_initialise(Lattice<Real>& lat, const BenchmarkConfig& cfg) {
  const double k = 2.0 * M_PI / cfg.size;
  lat.initialise([&](int x, int y, int z) {
    Macroscopic<Real> m{};
    m.rho = Real(1);
    m.u = {Real(0.01 * std::sin(k * x) * std::cos(k * y) * std::cos(k * z)),
           Real(-0.01 * std::cos(k * x) * std::sin(k * y) * std::cos(k * z)), Real(0)};
    return m;
  });
  if (cfg.with_force)
    lat.fill_force({1e-6, 0.0, 0.0});
}

// A tuned prefetch distance: steps until both parities have their choice (an even number of
// steps: the tuner's rounds are whole pairs). Nothing for a fixed distance.
template <class Real>
void finish_tuning(Lattice<Real>& lat) {
  if (const auto* tuner = lat.prefetch_tuner())
    while (tuner->tuning())
      lat.step();
}

// Each kernel's better rate of two measurements (and the best of those).
BandwidthResult better_of(const BandwidthResult& a, const BandwidthResult& b) {
  BandwidthResult r = a;
  r.copy_gb_s = std::max(a.copy_gb_s, b.copy_gb_s);
  r.triad_gb_s = std::max(a.triad_gb_s, b.triad_gb_s);
  r.copy_nt_gb_s = std::max(a.copy_nt_gb_s, b.copy_nt_gb_s);
  r.update_gb_s = std::max(a.update_gb_s, b.update_gb_s);
  r.update19_gb_s = std::max(a.update19_gb_s, b.update19_gb_s);
  r.best_gb_s = std::max(a.best_gb_s, b.best_gb_s);
  return r;
}

template <class Real>
Measured time_lattice(const BenchmarkConfig& cfg, int prefetch_bytes) {
  const LatticeConfig lc = bench_config(cfg, prefetch_bytes);
  Lattice<Real> lat(lc);
  bench_initialise(lat, cfg);
  for (int s = 0; s < 2; ++s) // warm-up: one A/B pair
    lat.step();
  finish_tuning(lat);
  // Timed in blocks of even length; the best block is reported, as STREAM reports its best
  // repetition, so that both sides of the roofline ratio are measured the same way on a shared,
  // noisy machine. The mean over all blocks is reported too.
  const int steps = cfg.steps + (cfg.steps % 2);
  const int blocks = std::max(1, std::min(5, steps / 2));
  const int per_block = std::max(2, (steps / blocks) & ~1);
  double sec = 0.0, best = std::numeric_limits<double>::infinity();
  for (int b = 0; b < blocks; ++b) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int s = 0; s < per_block; ++s)
      lat.step();
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sec += dt;
    best = std::min(best, dt);
  }
  const double cells = double(lat.cells());
  // The lattice is the only large allocation alive here: the process's huge pages are its own.
  const double huge = std::min(1.0, double(anon_huge_page_bytes()) / double(lat.memory_bytes()));
  return {cells * per_block / best * 1e-6,
          cells * per_block * blocks / sec * 1e-6,
          sec,
          Lattice<Real>::bytes_per_cell(lc),
          huge,
          lat.prefetch_bytes_chosen(0),
          lat.prefetch_bytes_chosen(1)};
}

// --prefetch-scan: a lattice at each of the tuner's candidate distances and one tuned, stepped in
// turn one step at a time (so that every spell of a shared machine falls on all of them alike),
// the median MLUPS of their even and of their odd steps.
template <class Real>
void prefetch_scan(const BenchmarkConfig& cfg, const char* name,
                   std::vector<std::pair<std::string, double>>& out,
                   const std::function<void(const std::string&)>& log) {
  std::vector<int> dist(PrefetchTuner::candidates.begin(), PrefetchTuner::candidates.end());
  dist.push_back(prefetch_auto);
  std::vector<std::unique_ptr<Lattice<Real>>> lats;
  for (int d : dist) {
    lats.push_back(std::make_unique<Lattice<Real>>(bench_config(cfg, d)));
    bench_initialise(*lats.back(), cfg);
  }
  for (auto& l : lats) { // warm-up: one A/B pair; the tuned one's rounds
    l->step();
    l->step();
    finish_tuning(*l);
  }
  const int rounds = std::max(3, (cfg.steps + 1) / 2);
  std::vector<std::array<std::vector<double>, 2>> sec(lats.size());
  for (int r = 0; r < rounds; ++r)
    for (std::size_t k = 0; k < lats.size(); ++k)
      for (int s = 0; s < 2; ++s) {
        const int parity = int(lats[k]->time() % 2);
        const auto t0 = std::chrono::steady_clock::now();
        lats[k]->step();
        sec[k][parity].push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
  const double cells = double(lats.front()->cells());
  auto median_mlups = [&](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return cells / v[v.size() / 2] * 1e-6;
  };
  double best_fixed[2] = {0.0, 0.0}, tuned[2] = {0.0, 0.0};
  int best_bytes[2] = {0, 0};
  for (std::size_t k = 0; k < lats.size(); ++k) {
    const bool is_auto = dist[k] == prefetch_auto;
    const std::string label = is_auto ? std::string("auto") : fmt::format("{}", dist[k]);
    double m[2];
    for (int parity = 0; parity < 2; ++parity) {
      m[parity] = median_mlups(sec[k][parity]);
      out.emplace_back(fmt::format("prefetch_scan_mlups_{}_{}_{}", name, parity ? "odd" : "even", label),
                       m[parity]);
      if (is_auto)
        tuned[parity] = m[parity];
      else if (m[parity] > best_fixed[parity]) {
        best_fixed[parity] = m[parity];
        best_bytes[parity] = dist[k];
      }
    }
    log(fmt::format("  prefetch {:>4}{}: {:.1f} MLUPS even, {:.1f} odd (medians of {} steps each)", label,
                    is_auto ? fmt::format(" ({} / {} B)", lats[k]->prefetch_bytes_chosen(0),
                                          lats[k]->prefetch_bytes_chosen(1))
                            : std::string(" B"),
                    m[0], m[1], rounds));
  }
  for (int parity = 0; parity < 2; ++parity) {
    const char* p = parity ? "odd" : "even";
    out.emplace_back(fmt::format("prefetch_scan_best_fixed_bytes_{}_{}", name, p), best_bytes[parity]);
    out.emplace_back(fmt::format("prefetch_scan_auto_bytes_{}_{}", name, p),
                     lats.back()->prefetch_bytes_chosen(parity));
    out.emplace_back(fmt::format("prefetch_scan_auto_over_best_fixed_{}_{}", name, p),
                     tuned[parity] / best_fixed[parity]);
  }
}

Measured time_precision(const BenchmarkConfig& cfg, bool use_float, int prefetch_bytes) {
  return use_float ? time_lattice<float>(cfg, prefetch_bytes) : time_lattice<double>(cfg, prefetch_bytes);
}

} // namespace

double benchmark_memory_bytes(const BenchmarkConfig& cfg) {
  LatticeConfig full; // populations, force and velocity: the most a bench lattice holds
  full.with_force = true;
  const double per_cell = cfg.precision == BenchPrecision::Float ? Lattice<float>::bytes_per_cell(full)
                                                                 : Lattice<double>::bytes_per_cell(full);
  const double lattices = cfg.prefetch_scan ? double(PrefetchTuner::candidates.size() + 1) : 1.0;
  return lattices * std::pow(double(cfg.size), 3.0) * per_cell;
}

std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg) {
  if (cfg.size < 4 || cfg.size > 1024)
    throw std::invalid_argument(fmt::format("--size = {}; accepted: 4 to 1024 cells", cfg.size));
  if (cfg.steps < 1 || cfg.steps > 1000000)
    throw std::invalid_argument(fmt::format("--steps = {}; accepted: 1 to 1000000", cfg.steps));
  if (cfg.threads < 0 || cfg.threads > 4096)
    throw std::invalid_argument(fmt::format("--threads = {}; accepted: 0 (default) to 4096", cfg.threads));
  {
    LatticeConfig probe;
    probe.collision.kind = cfg.collision;
    probe.collision.tau = cfg.tau;
    probe.prefetch_bytes = cfg.prefetch_bytes;
    validate(probe);
  }
  const int threads = cfg.threads > 0 ? cfg.threads : omp_get_max_threads();
  std::vector<std::pair<std::string, double>> out;
  auto log = [&](const std::string& s) {
    if (cfg.log)
      *cfg.log << s << std::endl;
  };

  std::vector<int> thread_counts;
  if (cfg.thread_scan)
    for (int t = 1; t < threads; ++t)
      thread_counts.push_back(t);
  thread_counts.push_back(threads);

  const bool do_double = cfg.precision != BenchPrecision::Float;
  const bool do_float = cfg.precision != BenchPrecision::Double;
  const double cells = double(cfg.size) * cfg.size * cfg.size;

  out.emplace_back("size", cfg.size);
  out.emplace_back("cells", cells);
  out.emplace_back("threads", threads);
  out.emplace_back("tau", cfg.tau);
  out.emplace_back("with_force", cfg.with_force ? 1.0 : 0.0);

  double mlups_d_full = 0.0, mlups_f_full = 0.0, bw_full = 0.0;
  std::vector<std::pair<int, std::array<double, 2>>> scan; // threads -> (mlups of the first precision,
                                                           // the 19-array update's GB/s)
  auto log_bandwidth = [&](const BandwidthResult& bw) {
    log(fmt::format("  copy {:.1f} GB/s, triad {:.1f} GB/s, non-temporal copy {:.1f} GB/s, in-place update "
                    "{:.1f} GB/s (19 arrays together {:.1f} GB/s)",
                    bw.copy_gb_s, bw.triad_gb_s, bw.copy_nt_gb_s, bw.update_gb_s, bw.update19_gb_s));
  };
  for (int t : thread_counts) {
    omp_set_num_threads(t);
    log(fmt::format("threads {}: measuring memory bandwidth over {:.2f} GB ...", t, cfg.stream_bytes * 1e-9));
    const BandwidthResult bw_before = measure_bandwidth(cfg.stream_bytes);
    log_bandwidth(bw_before);
    const std::string suffix = (t == threads) ? "" : fmt::format("_t{}", t);
    // One precision at t threads: its figures into `out` (named after it), its best-block MLUPS
    // returned.
    auto measure = [&](bool use_float) {
      const char* name = use_float ? "float" : "double";
      log(fmt::format("  lattice {}^3 {} {} ...", cfg.size, name, to_string(cfg.collision)));
      const Measured m = time_precision(cfg, use_float, cfg.prefetch_bytes);
      log(fmt::format(
          "  {:.1f} MLUPS best block, {:.1f} mean ({:.2f} s); {:.0f} % of the lattice in huge pages; "
          "software prefetch {} / {} B at even / odd time{}",
          m.mlups, m.mlups_mean, m.seconds, 100.0 * m.huge_page_fraction, m.prefetch_even, m.prefetch_odd,
          cfg.prefetch_bytes == prefetch_auto ? " (tuned)" : ""));
      if (t != threads) {
        out.emplace_back(fmt::format("mlups_{}{}", name, suffix), m.mlups);
        return m.mlups;
      }
      out.emplace_back(fmt::format("prefetch_bytes_even_{}", name), m.prefetch_even);
      out.emplace_back(fmt::format("prefetch_bytes_odd_{}", name), m.prefetch_odd);
      if (cfg.prefetch_bytes != 0) {
        const Measured n = time_precision(cfg, use_float, 0);
        log(fmt::format("  without software prefetch: {:.1f} MLUPS best block", n.mlups));
        out.emplace_back(fmt::format("mlups_{}_no_prefetch", name), n.mlups);
        out.emplace_back(fmt::format("prefetch_speedup_{}", name), m.mlups / n.mlups);
      }
      if (cfg.prefetch_scan) {
        log(fmt::format("  prefetch scan, {} lattices stepped in turn ...",
                        PrefetchTuner::candidates.size() + 1));
        use_float ? prefetch_scan<float>(cfg, name, out, log) : prefetch_scan<double>(cfg, name, out, log);
      }
      out.emplace_back(fmt::format("mlups_mean_{}", name), m.mlups_mean);
      out.emplace_back(fmt::format("bytes_per_cell_{}", name), m.bytes_per_cell_storage);
      out.emplace_back(fmt::format("huge_page_fraction_{}", name), m.huge_page_fraction);
      return m.mlups;
    };
    double first = 0.0;
    if (do_double) {
      first = measure(false);
      if (t == threads)
        mlups_d_full = first;
    }
    if (do_float && (t == threads || !do_double)) {
      const double mlups = measure(true);
      if (!do_double)
        first = mlups;
      if (t == threads)
        mlups_f_full = mlups;
    }
    // The streams again after the lattice, and each kernel's better rate of the two: a slow spell
    // of a shared machine at one end no longer sets the roofline's reference (one over both ends
    // still can).
    log("  memory bandwidth again, after the lattice ...");
    const BandwidthResult bw_after = measure_bandwidth(cfg.stream_bytes);
    log_bandwidth(bw_after);
    const BandwidthResult bw = better_of(bw_before, bw_after);
    if (t != threads)
      out.emplace_back("stream_gb_s" + suffix, bw.best_gb_s);
    else {
      bw_full = bw.best_gb_s;
      out.emplace_back("stream_copy_gb_s", bw.copy_gb_s);
      out.emplace_back("stream_triad_gb_s", bw.triad_gb_s);
      out.emplace_back("stream_copy_nt_gb_s", bw.copy_nt_gb_s);
      out.emplace_back("stream_update_gb_s", bw.update_gb_s);
      out.emplace_back("stream_update19_gb_s", bw.update19_gb_s);
      out.emplace_back("stream_gb_s_before_lattice", bw_before.best_gb_s);
      out.emplace_back("stream_gb_s_after_lattice", bw_after.best_gb_s);
    }
    // The scan's bandwidth speed-up from one kernel at every thread count (the lattice's own
    // lines), not from whichever of the five was quickest at each.
    scan.push_back({t, {first, bw.update19_gb_s}});
  }

  // Minimal traffic of one D3Q19 update: read and write 19 populations (+ the force if used).
  const double force_bytes_d = cfg.with_force ? 3 * 8.0 : 0.0;
  const double force_bytes_f = cfg.with_force ? 3 * 4.0 : 0.0;
  const double bpl_d = 2.0 * 19 * 8 + force_bytes_d, bpl_f = 2.0 * 19 * 4 + force_bytes_f;
  out.emplace_back("stream_gb_s", bw_full);
  if (do_double && do_float) {
    out.emplace_back("mlups_double", mlups_d_full);
    out.emplace_back("mlups_float", mlups_f_full);
    out.emplace_back("float_over_double", mlups_f_full / mlups_d_full);
    out.emplace_back("roofline_fraction_double", mlups_d_full * 1e6 * bpl_d / (bw_full * 1e9));
    out.emplace_back("roofline_fraction_float", mlups_f_full * 1e6 * bpl_f / (bw_full * 1e9));
  }
  const double mlups = do_double ? mlups_d_full : mlups_f_full;
  const double bpl = do_double ? bpl_d : bpl_f;
  out.emplace_back("mlups", mlups);
  out.emplace_back("bytes_per_lup", bpl);
  out.emplace_back("roofline_fraction", mlups * 1e6 * bpl / (bw_full * 1e9));
  if (cfg.thread_scan && scan.size() > 1) {
    const auto& one = scan.front().second;
    const auto& all = scan.back().second;
    out.emplace_back("speedup_mlups", all[0] / one[0]);
    out.emplace_back("speedup_bandwidth", all[1] / one[1]);
  }
  // Memory of the solver's storage (populations + force + velocity) per cell and for the paper's
  // base case of 360 x 360 x 300 cells.
  LatticeConfig full;
  full.with_force = true;
  full.store_velocity = true;
  const double per_cell_d = Lattice<double>::bytes_per_cell(full);
  const double per_cell_f = Lattice<float>::bytes_per_cell(full);
  out.emplace_back("memory_bytes_per_cell_double", per_cell_d);
  out.emplace_back("memory_bytes_per_cell_float", per_cell_f);
  out.emplace_back("memory_base_case_gb_double", per_cell_d * 360.0 * 360.0 * 300.0 * 1e-9);
  out.emplace_back("memory_base_case_gb_float", per_cell_f * 360.0 * 360.0 * 300.0 * 1e-9);
  omp_set_num_threads(threads);
  return out;
}

} // namespace lbmix::lbm
