#include "ibm/benchmark.hpp"

#include "ibm/block_forcing.hpp"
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
#include <numbers>
#include <random>
#include <sstream>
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
      throw std::invalid_argument("ibm bench: --spheres = " + std::to_string(cfg.spheres) +
                                  ": no room for sphere " + std::to_string(bodies.size() + 1) + " in " +
                                  std::to_string(1000L * cfg.spheres) +
                                  " random tries; accepted: fewer spheres for this --size and --radius");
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

// The spheres in groups whose support boxes share no node (greedy, in index order): the block
// passes below scatter a group's spheres in parallel. Boxes are tested by the periodic distance of
// their centres on every axis against their width and a node of margin.
std::vector<std::vector<std::size_t>> disjoint_groups(const RigidBodies& bodies, double half_box, double L) {
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    auto apart = [&](std::size_t o) {
      for (int d = 0; d < 3; ++d) {
        double dx = std::fabs(bodies.centre[d][b] - bodies.centre[d][o]);
        dx = std::min(dx, L - dx);
        if (dx > 2.0 * half_box + 2.0)
          return true;
      }
      return false;
    };
    std::size_t g = 0;
    while (g < groups.size() && !std::all_of(groups[g].begin(), groups[g].end(), apart))
      ++g;
    if (g == groups.size())
      groups.emplace_back();
    groups[g].push_back(b);
  }
  return groups;
}

// Thread time (summed over the threads) of each part of one pass of the spheres' forcing as the
// coupled step runs it (coupling/src/step/stages.cpp, ibm/block_forcing.hpp): per sphere its markers
// posed, its support box (the marker sphere, the kernel's half width and a node) gathered into a
// dense block, the sweeps on the block, the block scattered back; the spheres of a group in
// parallel, each thread with its own block and scratch; and the pass's wall time.
struct BlockPass {
  double pose = 0, gather = 0, forcing = 0, load = 0, scatter = 0, wall = 0;
};
struct BlockWork {
  GridBlock block;
  BlockForcingScratch scratch;
  MarkerSet markers; // the sphere being forced, posed here (as the coupled step does)
};

// Each sphere's support box and runs, found once (the coupled step finds them while it plans the
// supports, outside its IB stage): the coupled step's support (support_box, support_runs) for the
// marker sphere, whose internal-fluid ball lies inside it for these radii; the box half_box wide
// about the centre (the marker radius, the kernel's half width and a node).
struct Support {
  std::array<int, 6> box{};
  std::vector<BlockRun> runs;
};

std::vector<Support> sphere_supports(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                                     const RigidBodies& bodies, double radius, Kernel kernel,
                                     double half_box) {
  const double reach = kernel_half_width(kernel);
  std::vector<Support> out(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    SupportShape shape;
    shape.centre = {bodies.centre[0][b], bodies.centre[1][b], bodies.centre[2][b]};
    shape.surface_radius = radius;
    shape.reach = reach;
    out[b].box = support_box(n, periodic, shape.centre, half_box);
    support_runs(n, periodic, out[b].box, shape, out[b].runs);
  }
  return out;
}

template <class Real>
BlockPass block_pass(const GridView<Real>& g, const RigidBodies& bodies, Kernel kernel,
                     const std::vector<Support>& supports,
                     const std::vector<std::vector<std::size_t>>& groups, const ForcingConfig& fc,
                     std::vector<BlockWork>& work, BodyLoads& loads) {
  using clock = std::chrono::steady_clock;
  auto since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  double pose = 0, gather = 0, forcing = 0, load = 0, scatter = 0;
  const auto start = clock::now();
#pragma omp parallel reduction(+ : pose, gather, forcing, load, scatter)
  {
    BlockWork& w = work[std::size_t(omp_get_thread_num())];
    for (const auto& group : groups) {
      const std::ptrdiff_t count = std::ptrdiff_t(group.size());
#pragma omp for schedule(dynamic)
      for (std::ptrdiff_t q = 0; q < count; ++q) {
        const std::size_t b = group[std::size_t(q)];
        const Support& sp = supports[b];
        auto t = clock::now();
        pose_body_into(bodies, b, w.markers);
        pose += since(t);
        t = clock::now();
        w.block.reshape(sp.box);
        w.block.gather(g, sp.runs.data(), sp.runs.size());
        gather += since(t);
        t = clock::now();
        block_direct_forcing(g.n, g.periodic, g.spacing, kernel, w.block, w.markers, 0, w.markers.size(), fc,
                             w.scratch);
        forcing += since(t);
        t = clock::now();
        body_load(bodies, b, w.markers, 0, g.spacing, loads); // from the markers in cache
        load += since(t);
        t = clock::now();
        w.block.scatter(g, sp.runs.data(), sp.runs.size());
        scatter += since(t);
      }
    }
  }
  return {pose, gather, forcing, load, scatter, since(start)};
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

  // The spheres' forcing of the coupled step (block_pass), with the forcing cut after its parts:
  // the stencils alone (no sweep, no error), and an interpolation, then a spreading, more; the whole
  // forcing is base_case_iterations sweeps and the interpolation of the error left.
  const double half_box = cfg.radius + kernel_half_width(cfg.kernel) + 1.0;
  const auto groups = disjoint_groups(bodies, half_box, cfg.n);
  const auto supports = sphere_supports(g.n, g.periodic, bodies, cfg.radius, cfg.kernel, half_box);
  double support_nodes = 0.0; // the support cells of all spheres
  for (const Support& sp : supports)
    for (const BlockRun& r : sp.runs)
      support_nodes += r.count;
  std::vector<BlockWork> work(static_cast<std::size_t>(omp_get_max_threads()));
  BodyLoads block_loads = loads; // sized for the bodies; each pass takes every sphere's load
  auto best_pass = [&](int iterations, bool final_error) {
    ForcingConfig bc;
    bc.response = 1.0; // the coupled step's (rho_f = 1)
    bc.max_iterations = iterations;
    bc.measure_final_error = final_error;
    const double inf = std::numeric_limits<double>::infinity();
    BlockPass best{inf, inf, inf, inf, inf, inf};
    for (int r = 0; r < repeats; ++r) { // the best of the repeats, part by part
      const BlockPass p = block_pass(g, bodies, cfg.kernel, supports, groups, bc, work, block_loads);
      best = {std::min(best.pose, p.pose),       std::min(best.gather, p.gather),
              std::min(best.forcing, p.forcing), std::min(best.load, p.load),
              std::min(best.scatter, p.scatter), std::min(best.wall, p.wall)};
    }
    return best;
  };
  const double t_stencils = best_pass(0, false).forcing;
  const double t_interp_block = best_pass(0, true).forcing;
  const double t_spread_block = best_pass(1, false).forcing;
  const BlockPass full = best_pass(cfg.base_case_iterations, true);
  const double per_sphere = static_cast<double>(bodies.templates[0].size());
  const double base = cfg.base_case_spheres * per_sphere;
  const double sphere_rate = markers / full.wall;
  const double base_step = base / sphere_rate; // the loads taken in the pass, as the coupled step does
  if (cfg.log)
    *cfg.log << "ibm bench: the spheres' forcing (pose, gather, " << cfg.base_case_iterations
             << " sweeps and the error left, load, scatter) " << sphere_rate
             << " markers/s; estimated base-case step of it with the body loads " << base_step << " s\n";
  const double ns = 1e9 / markers;
  return {{"threads", static_cast<double>(omp_get_max_threads())},
          {"markers_per_sphere", per_sphere},
          {"markers_total", markers},
          {"pose_markers_per_s", markers / t_pose},
          {"plan_markers_per_s", markers / t_plan},
          {"interp_markers_per_s", markers / t_interp},
          {"spread_markers_per_s", markers / t_spread},
          {"forcing_iteration_markers_per_s", markers / t_iter},
          {"loads_markers_per_s", markers / t_loads},
          {"block_pose_ns_per_marker", full.pose * ns},
          {"block_stencil_ns_per_marker", t_stencils * ns},
          {"block_interp_ns_per_marker", (t_interp_block - t_stencils) * ns},
          {"block_spread_ns_per_marker", (t_spread_block - t_interp_block) * ns},
          {"block_forcing_ns_per_marker", full.forcing * ns},
          {"block_gather_ns_per_node", full.gather * 1e9 / support_nodes},
          {"block_scatter_ns_per_node", full.scatter * 1e9 / support_nodes},
          {"block_nodes_per_sphere", support_nodes / static_cast<double>(bodies.size())},
          {"sphere_forcing_markers_per_s", sphere_rate},
          {"base_case_markers", base},
          {"base_case_ib_step_s", base_step}};
}

} // namespace

std::vector<std::pair<std::string, double>> run_benchmark(const BenchmarkConfig& cfg) {
  auto reject = [](const std::string& option, const std::string& value, const std::string& accepted) {
    throw std::invalid_argument("ibm bench: " + option + " = " + value + "; accepted: " + accepted);
  };
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  // The grid's six arrays stay below 6.5 GB in double at the largest size.
  if (cfg.n < 8 || cfg.n > 512)
    reject("--size", std::to_string(cfg.n), "8 to 512 nodes");
  if (cfg.spheres < 1)
    reject("--spheres", std::to_string(cfg.spheres), ">= 1");
  // A support box (the sphere, the kernel's half width and a node) strictly narrower than the
  // grid: its nodes map to distinct grid nodes (block_forcing.hpp), and a box that spans a whole
  // periodic axis would need the coupled step's clamping.
  const double h = kernel_half_width(cfg.kernel) + 1.0;
  const double max_radius = (cfg.n - 3.0) / 2.0 - h;
  if (!(max_radius > 1.0)) // no sphere of radius 1 fits: the size is what is wrong
    reject("--size", std::to_string(cfg.n),
           std::to_string(int(std::floor(2.0 * (h + 1.0) + 3.0)) + 1) + " to 512 nodes for --kernel " +
               std::string(kernel_name(cfg.kernel)) + " (a support box of a sphere of radius 1, 2 (1 + " +
               num(h) + ") + 3 nodes, narrower than the grid)");
  if (!(cfg.radius > 0.0) || !(cfg.radius < max_radius))
    reject("--radius", num(cfg.radius),
           "> 0 and < " + num(max_radius) + " grid spacings for --size " + std::to_string(cfg.n) +
               " and --kernel " + std::string(kernel_name(cfg.kernel)) + " (a support box, 2 (radius + " +
               num(h) + ") + 3 nodes, narrower than the grid)");
  // Random sequential placement without overlap jams near a volume fraction of 0.38: 0.3 at most.
  const double max_spheres =
      std::floor(0.3 * std::pow(double(cfg.n), 3) / (4.0 / 3.0 * std::numbers::pi * std::pow(cfg.radius, 3)));
  if (cfg.spheres > max_spheres)
    reject("--spheres", std::to_string(cfg.spheres),
           "1 to " + num(max_spheres) + " for --size " + std::to_string(cfg.n) + " and --radius " +
               num(cfg.radius) + " (a volume fraction of 0.3)");
  // Markers: about 4 pi r^2 / s^2 a sphere, 20 million in all at most (some 2 GB of marker arrays).
  const double markers =
      4.0 * std::numbers::pi * cfg.radius * cfg.radius / (cfg.spacing * cfg.spacing) * cfg.spheres;
  if (!(cfg.spacing > 0.0) || !(markers <= 2e7))
    reject("--marker-spacing", num(cfg.spacing),
           "> 0 grid spacings, at most 2e7 markers in all (" + num(cfg.spheres) + " spheres of radius " +
               num(cfg.radius) + " need a spacing >= " +
               num(std::sqrt(4.0 * std::numbers::pi * cfg.radius * cfg.radius * cfg.spheres / 2e7)) + ")");
  if (cfg.repeats < 1)
    reject("--repeats", std::to_string(cfg.repeats), ">= 1");
  if (cfg.base_case_iterations < 1)
    reject("--iterations", std::to_string(cfg.base_case_iterations), ">= 1 sweeps");
  return cfg.double_precision ? bench<double>(cfg) : bench<float>(cfg);
}

} // namespace lbmix::ibm
