#include "ibm/benchmark.hpp"

#include "ibm/direct_forcing.hpp"
#include "ibm/grid_view.hpp"
#include "ibm/rigid_bodies.hpp"
#include "ibm/sphere_surface.hpp"
#include "ibm/transfer.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace lbmix::ibm {

namespace {

// Best of `repeats` wall-clock times of f(), in seconds.
template <class F>
double best_time(int repeats, F&& f) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    const auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double>(t1 - t0).count());
  }
  return best;
}

// Spheres at random, non-overlapping positions (rejection sampling) in a periodic cube.
RigidBodies random_spheres(const BenchmarkConfig& cfg) {
  RigidBodies bodies;
  const std::int32_t tid = bodies.add_template(sphere_markers(cfg.radius, cfg.spacing));
  std::mt19937_64 rng(cfg.seed);
  std::uniform_real_distribution<double> pos(0.0, cfg.n);
  std::uniform_real_distribution<double> vel(-0.01, 0.01);
  const double min_dist2 = 4.0 * cfg.radius * cfg.radius;
  const double L = cfg.n;
  long attempts = 0;
  while (static_cast<int>(bodies.size()) < cfg.spheres) {
    if (++attempts > 1000L * cfg.spheres)
      throw std::invalid_argument("ibm bench: cannot place that many spheres without overlap");
    const Vec3 c{pos(rng), pos(rng), pos(rng)};
    bool free = true;
    for (std::size_t b = 0; b < bodies.size() && free; ++b) {
      double d2 = 0.0;
      for (int d = 0; d < 3; ++d) {
        double dx = std::fabs(c[d] - bodies.centre[d][b]);
        dx = std::min(dx, L - dx); // periodic distance
        d2 += dx * dx;
      }
      free = d2 >= min_dist2;
    }
    if (free)
      bodies.add_body(tid, c, {vel(rng), vel(rng), vel(rng)}, {vel(rng), vel(rng), vel(rng)});
  }
  return bodies;
}

template <class Real>
std::vector<std::pair<std::string, double>> bench(const BenchmarkConfig& cfg) {
  Grid<Real> grid({cfg.n, cfg.n, cfg.n}, {true, true, true}, 1.0);
  GridView<Real> g = grid.view();
  RigidBodies bodies = random_spheres(cfg);
  MarkerSet m;
  pose_markers(bodies, m);
  const double markers = static_cast<double>(m.size());
  const int repeats = std::max(1, cfg.repeats);
  if (cfg.log)
    *cfg.log << "ibm bench: " << bodies.size() << " spheres, " << m.size() << " markers, "
             << kernel_name(cfg.kernel) << ", " << omp_get_max_threads() << " threads\n";

  const double t_pose = best_time(repeats, [&] { pose_markers(bodies, m); });
  SpreadPlan plan;
  const double t_plan = best_time(repeats, [&] { plan.build(g.n, g.periodic, g.spacing, cfg.kernel, m); });
  const double t_interp = best_time(repeats, [&] { interpolate(g, cfg.kernel, m); });
  for (int d = 0; d < 3; ++d)
    std::fill(m.force[d].begin(), m.force[d].end(), 1e-3);
  const std::array<const double*, 3> src{m.force[0].data(), m.force[1].data(), m.force[2].data()};
  const double t_spread = best_time(repeats, [&] { spread(g, plan, m, src, 1.0, 0.5); });
  ForcingConfig fc;
  fc.max_iterations = 1;
  fc.measure_final_error = false;
  const double t_iter = best_time(repeats, [&] { direct_forcing(g, plan, m, fc); });
  BodyLoads loads;
  const double t_loads = best_time(repeats, [&] { body_loads(bodies, m, g.spacing, loads); });

  const double per_sphere = static_cast<double>(bodies.templates[0].size());
  const double base = cfg.base_case_spheres * per_sphere;
  const double base_step =
      base * (t_pose + t_plan + cfg.base_case_iterations * t_iter + t_interp + t_loads) / markers;
  if (cfg.log)
    *cfg.log << "ibm bench: estimated base-case IB step " << base_step << " s\n";
  return {{"threads", static_cast<double>(omp_get_max_threads())},
          {"markers_per_sphere", per_sphere},
          {"markers_total", markers},
          {"pose_markers_per_s", markers / t_pose},
          {"plan_markers_per_s", markers / t_plan},
          {"interp_markers_per_s", markers / t_interp},
          {"spread_markers_per_s", markers / t_spread},
          {"forcing_iteration_markers_per_s", markers / t_iter},
          {"loads_markers_per_s", markers / t_loads},
          {"base_case_markers", base},
          {"base_case_ib_step_s", base_step}};
}

} // namespace

std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg) {
  if (cfg.n < 8 || cfg.spheres < 1 || !(cfg.radius > 0.0) || !(cfg.spacing > 0.0))
    throw std::invalid_argument("ibm bench: need n >= 8, spheres >= 1, radius > 0, spacing > 0");
  return cfg.double_precision ? bench<double>(cfg) : bench<float>(cfg);
}

} // namespace lbmix::ibm
