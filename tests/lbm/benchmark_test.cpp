// `lbmix bench lbm`'s figures (lbm/benchmark.hpp): the names checks rely on and their bounds, not
// their speed (benchmarks measure speed; tests do not time).
#include "lbm/benchmark.hpp"
#include "lbm/memory_bandwidth.hpp"
#include "lbm/prefetch_tuner.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <map>
#include <string>

using namespace lbmix::lbm;

namespace {
std::map<std::string, double> figures(const BenchmarkConfig& cfg) {
  std::map<std::string, double> m;
  for (const auto& [k, v] : run_benchmark(cfg))
    m[k] = v;
  return m;
}
std::string key(const std::string& a, const std::string& b, const std::string& c = "") {
  return a + b + c;
}
bool is_candidate(double bytes) {
  const auto& c = PrefetchTuner::candidates;
  return std::find(c.begin(), c.end(), int(bytes)) != c.end();
}
} // namespace

// The default (tuned) distance reports what the timed steps took; the scan reports every candidate
// and the tuned lattice, each parity, with the tuned one's choice among the candidates.
TEST(LbmBenchmark, TunedDistanceAndPrefetchScanAreReported) {
  BenchmarkConfig cfg;
  cfg.size = 12;
  cfg.steps = 4;
  cfg.with_force = true;
  cfg.prefetch_scan = true;
  cfg.stream_bytes = std::size_t(1) << 22;
  const auto f = figures(cfg);
  for (const char* p : {"even", "odd"}) {
    const std::string par(p);
    ASSERT_TRUE(f.count(key("prefetch_bytes_", par, "_double"))) << p;
    EXPECT_TRUE(is_candidate(f.at(key("prefetch_bytes_", par, "_double")))) << p;
    for (int d : PrefetchTuner::candidates) {
      std::string bytes(1, '_');
      bytes += std::to_string(d);
      EXPECT_GT(f.at(key("prefetch_scan_mlups_double_", par, bytes)), 0.0) << p << " " << d;
    }
    EXPECT_GT(f.at(key("prefetch_scan_mlups_double_", par, "_auto")), 0.0) << p;
    EXPECT_TRUE(is_candidate(f.at(key("prefetch_scan_auto_bytes_double_", par)))) << p;
    EXPECT_TRUE(is_candidate(f.at(key("prefetch_scan_best_fixed_bytes_double_", par)))) << p;
    EXPECT_GT(f.at(key("prefetch_scan_auto_over_best_fixed_double_", par)), 0.0) << p;
  }
  EXPECT_TRUE(f.count("mlups_double_no_prefetch"));
  EXPECT_GT(f.at("roofline_fraction"), 0.0);
}

// A fixed distance is what every step takes; no scan figures unless asked.
TEST(LbmBenchmark, FixedDistanceIsTaken) {
  BenchmarkConfig cfg;
  cfg.size = 10;
  cfg.steps = 2;
  cfg.prefetch_bytes = 192;
  cfg.stream_bytes = std::size_t(1) << 22;
  const auto f = figures(cfg);
  EXPECT_EQ(f.at("prefetch_bytes_even_double"), 192.0);
  EXPECT_EQ(f.at("prefetch_bytes_odd_double"), 192.0);
  EXPECT_EQ(f.count("prefetch_scan_mlups_double_even_auto"), 0u);
}

// The bandwidth reference of the roofline: all five kernels give a finite, positive rate, and the
// reference is the highest of them, the 19-array in-place update (the lattice's own lines) included;
// the bench reports that reference as stream_gb_s, the better of a measurement before the lattice and
// one after it.
TEST(LbmBenchmark, BandwidthReferenceIsTheBestOfItsKernels) {
  const BandwidthResult bw = measure_bandwidth(std::size_t(1) << 22, 2);
  for (double g : {bw.copy_gb_s, bw.triad_gb_s, bw.update_gb_s, bw.update19_gb_s}) {
    EXPECT_GT(g, 0.0);
    EXPECT_TRUE(std::isfinite(g));
  }
  EXPECT_EQ(bw.best_gb_s,
            std::max({bw.copy_gb_s, bw.triad_gb_s, bw.copy_nt_gb_s, bw.update_gb_s, bw.update19_gb_s}));
  EXPECT_GT(measure_update19(std::size_t(1) << 22, 1), 0.0);
  // Too small for a chunk of 8 elements of each array (19 x 64 B) or for the three arrays: rates 0,
  // not a division by a zero time.
  EXPECT_EQ(measure_update19(19 * 64 - 1, 1), 0.0);
  const BandwidthResult tiny = measure_bandwidth(3 * 64 - 1, 1);
  EXPECT_EQ(tiny.best_gb_s, 0.0);
  EXPECT_EQ(tiny.update19_gb_s, 0.0);
  BenchmarkConfig cfg;
  cfg.size = 8;
  cfg.steps = 2;
  cfg.stream_bytes = std::size_t(1) << 22;
  const auto f = figures(cfg);
  ASSERT_TRUE(f.count("stream_update19_gb_s"));
  EXPECT_GT(f.at("stream_update19_gb_s"), 0.0);
  EXPECT_GE(f.at("stream_gb_s"), f.at("stream_update19_gb_s"));
  EXPECT_GE(f.at("stream_gb_s"), f.at("stream_update_gb_s"));
  // Measured before and after the lattice; the reference is the better of the two.
  ASSERT_TRUE(f.count("stream_gb_s_before_lattice") && f.count("stream_gb_s_after_lattice"));
  EXPECT_EQ(f.at("stream_gb_s"),
            std::max(f.at("stream_gb_s_before_lattice"), f.at("stream_gb_s_after_lattice")));
}

// The compute probe (the arithmetic reference of `bench coupled --thread-scan`) runs and gives a
// positive, finite time (its speed is not tested).
TEST(LbmBenchmark, ComputeProbeGivesATime) {
  const double t = measure_compute_seconds(10000, 2);
  EXPECT_GT(t, 0.0);
  EXPECT_TRUE(std::isfinite(t));
}
