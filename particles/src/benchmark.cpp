#include "particles/benchmark.hpp"

#include "particles/hard_sphere_events.hpp"
#include "particles/placement.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lbmix::particles {

namespace {
struct GasResult {
  double step_s = 0.0;
  double collisions = 0.0;
  double seconds = 0.0;
  double drift = 0.0;
  double overlap = 0.0;
};

GasResult run_gas(int n, const BenchmarkConfig& cfg) {
  const double a = 1.0;
  const double side = std::cbrt(n * (4.0 / 3.0) * std::numbers::pi * a * a * a / cfg.packing_fraction);
  const Box box = Box::walls(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(side));
  Random rng(cfg.seed + static_cast<std::uint64_t>(n));
  const std::vector<double> radii(static_cast<std::size_t>(n), a);
  const auto x = random_sequential_addition(radii, box, box.lo, box.hi, rng);
  SphereSet s;
  s.reserve(x.size());
  for (const auto& p : x)
    s.add(p, a, 1.0, 0, Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()));
  const double v_rms = std::sqrt(2.0 * translational_kinetic_energy(s) / (s.mass(0) * n));
  const double dt = cfg.displacement_per_step_over_radius * a / v_rms;
  EventConfig ec;
  ec.model = CollisionModel{1.0, 0.0};
  HardSphereEvents events(box, ec);
  const double e0 = kinetic_energy(s);
  GasResult r;
  for (int step = 0; step < cfg.steps; ++step) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepStats st = events.advance_with_collisions(s, dt);
    r.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.collisions += static_cast<double>(st.sphere_events + st.wall_events);
    r.overlap = std::max(r.overlap, st.start_max_overlap_over_radius);
  }
  // The state after the last step (the stats report each step's start).
  r.overlap = std::max(r.overlap, events.advance_with_collisions(s, 0.0).start_max_overlap_over_radius);
  r.drift = std::abs(kinetic_energy(s) - e0) / e0;
  r.step_s = r.seconds / cfg.steps;
  return r;
}
} // namespace

std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg) {
  if (cfg.spheres.empty() || cfg.steps < 1)
    throw std::invalid_argument("particles::BenchmarkConfig: need at least one size and one step");
  std::vector<std::pair<std::string, double>> out;
  double total_c = 0.0, total_s = 0.0, drift = 0.0, overlap = 0.0;
  std::vector<double> lx, ly;
  for (int n : cfg.spheres) {
    if (n < 2)
      throw std::invalid_argument("particles::BenchmarkConfig.spheres: need at least 2 spheres");
    const GasResult r = run_gas(n, cfg);
    const std::string tag = "_n" + std::to_string(n);
    out.emplace_back("step_wall_s" + tag, r.step_s);
    out.emplace_back("collisions_per_s" + tag, r.collisions / r.seconds);
    out.emplace_back("collisions" + tag, r.collisions);
    out.emplace_back("energy_rel_drift" + tag, r.drift);
    out.emplace_back("max_overlap_over_radius" + tag, r.overlap);
    if (cfg.log)
      *cfg.log << "particles bench: N = " << n << ", " << r.step_s << " s/step, " << r.collisions
               << " collisions, energy drift " << r.drift << "\n";
    total_c += r.collisions;
    total_s += r.seconds;
    drift = std::max(drift, r.drift);
    overlap = std::max(overlap, r.overlap);
    lx.push_back(std::log(static_cast<double>(n)));
    ly.push_back(std::log(r.step_s));
  }
  out.emplace_back("collisions_per_s", total_c / total_s);
  out.emplace_back("energy_rel_drift", drift);
  out.emplace_back("max_overlap_over_radius", overlap);
  if (lx.size() >= 2) {
    double mx = 0.0, my = 0.0;
    for (std::size_t k = 0; k < lx.size(); ++k) {
      mx += lx[k];
      my += ly[k];
    }
    mx /= static_cast<double>(lx.size());
    my /= static_cast<double>(lx.size());
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t k = 0; k < lx.size(); ++k) {
      sxy += (lx[k] - mx) * (ly[k] - my);
      sxx += (lx[k] - mx) * (lx[k] - mx);
    }
    out.emplace_back("step_cost_exponent", sxx > 0.0 ? sxy / sxx : 0.0);
  }
  return out;
}

} // namespace lbmix::particles
