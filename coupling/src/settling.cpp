#include "coupling/settling.hpp"

#include "coupling/calibration.hpp"
#include "coupling/errors.hpp"
#include "coupling/progress.hpp"
#include "coupling/reference.hpp"
#include "coupling/suspension.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

namespace lbmix::coupling {

namespace {
// Simulated time per case: the experiment reaches the floor at about 4.0, 2.45, 1.64 s (E1-E3,
// validation.md) and E4 at about 1.2 s (120 mm at 0.12 m/s); half a second more shows the rest.
double default_end_time(std::string_view name) {
  if (name == "E1")
    return 4.8;
  if (name == "E2")
    return 3.2;
  if (name == "E3")
    return 2.2;
  return 1.8;
}
} // namespace

SettlingResult run_settling(const SettlingConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  const reference::TenCateCase* tc = nullptr;
  try {
    tc = &reference::ten_cate_case(cfg.case_name);
  } catch (const std::invalid_argument&) {
    throw InputError(fmt::format("--case = '{}'; accepted: E1, E2, E3, E4", cfg.case_name));
  }
  if (!(cfg.diameter_cells >= 4 && cfg.diameter_cells <= 64))
    throw InputError(fmt::format("--diameter-cells = {}; accepted: 4 to 64", cfg.diameter_cells));
  if (!(cfg.u_lattice > 0.001 && cfg.u_lattice <= 0.1))
    throw InputError(fmt::format("--u-lattice = {}; accepted: (0.001, 0.1]", cfg.u_lattice));
  const double d = reference::ten_cate_sphere_diameter, rho_f = tc->fluid_density;
  const double nu = tc->fluid_viscosity / rho_f;
  const double dx = d / cfg.diameter_cells;
  double dt = cfg.u_lattice * dx / tc->u_terminal;
  // tau = 3 nu dt/dx^2 + 1/2 <= tau_max
  dt = std::min(dt, (cfg.tau_max - 0.5) / 3.0 * dx * dx / nu);
  const Units units(dx, dt, rho_f, nu);

  SettlingResult r;
  r.case_name = cfg.case_name;
  r.dx_m = dx;
  r.dt_s = dt;
  r.tau = units.tau();
  r.nu_lattice = units.nu_lattice();
  r.radius = 0.5 * cfg.diameter_cells;
  r.input_radius = cfg.input_radius.value_or(r.radius - cfg.radius_offset);
  if (cfg.calibrate_radius && !cfg.input_radius) {
    CalibrationConfig cc;
    cc.target_radius = r.radius;
    cc.run.box = int(std::lround(4 * r.radius));
    cc.run.nu = r.nu_lattice;
    cc.run.collision = cfg.collision;
    cc.run.kernel = cfg.kernel;
    cc.run.forcing_iterations = cfg.forcing_iterations;
    cc.run.input_radius = r.input_radius;
    if (cfg.log)
      *cfg.log << fmt::format("calibrating the input radius for a = {} at nu = {:.5f} (box {}) ...\n",
                              r.radius, r.nu_lattice, cc.run.box);
    r.input_radius = calibrate(cc).input_radius;
  }
  r.u_max_experiment_m_s = tc->u_max;
  r.reynolds = tc->reynolds;
  r.stokes = tc->stokes;
  for (int a = 0; a < 3; ++a)
    r.cells[a] = int(std::lround(reference::ten_cate_container[a] / dx));

  SuspensionConfig sc;
  sc.lattice.size = r.cells;
  sc.lattice.boundaries = lbm::Boundaries::all_walls();
  sc.lattice.collision.kind = cfg.collision;
  sc.lattice.collision.tau = r.tau;
  sc.kernel = cfg.kernel;
  sc.forcing_iterations = cfg.forcing_iterations;
  sc.collision = {cfg.restitution, cfg.friction};
  sc.lubrication = true;
  if (cfg.lubrication_model)
    sc.lubrication_model = *cfg.lubrication_model;
  sc.lubrication_reference_radius = r.radius;
  sc.gravity = {0.0, 0.0, -units.acceleration(reference::ten_cate_gravity)};
  SphereInit s;
  // Floor plane at z = -1/2; sphere bottom 120 mm above it; centred in x and y.
  s.position = {0.5 * (r.cells[0] - 1), 0.5 * (r.cells[1] - 1),
                -0.5 + units.length(reference::ten_cate_initial_gap) + r.radius};
  s.radius = r.radius;
  s.input_radius = r.input_radius;
  s.density = reference::ten_cate_sphere_density / rho_f;
  Suspension sim(sc, {s});

  if (cfg.log) {
    units.print_table(*cfg.log, FlowScale{"d", d, "u_inf", tc->u_terminal});
    *cfg.log << fmt::format(
        "ten Cate {}: {} x {} x {} cells, a = {} (input radius {:.3f}), tau = {:.4f}, g = {:.3e}\n",
        cfg.case_name, r.cells[0], r.cells[1], r.cells[2], r.radius, r.input_radius, r.tau, -sc.gravity[2]);
  }
  const double end_time = cfg.end_time_s > 0 ? cfg.end_time_s : default_end_time(cfg.case_name);
  const long long steps = std::llround(end_time / dt);
  const long long every = std::max<long long>(1, steps / std::max(1, cfg.samples));
  Progress progress(cfg.log, steps, double(sim.lattice().cells()), 15.0);
  const double floor_z = -0.5;
  bool reached_floor = false;
  r.min_gap_m = 1e300;
  for (long long n = 1; n <= steps; ++n) {
    sim.step();
    const auto& p = sim.spheres().position[0];
    const auto& v = sim.spheres().velocity[0];
    const double gap = units.length_si(p[2] - r.radius - floor_z);
    const double u = -units.velocity_si(v[2]);
    if (!std::isfinite(gap) || !std::isfinite(u))
      throw NumericalError(fmt::format("settling run diverged at step {}", n));
    r.min_gap_m = std::min(r.min_gap_m, gap);
    if (u > r.u_max_m_s) {
      r.u_max_m_s = u;
      r.t_u_max_s = n * dt;
    }
    if (gap < 0.05 * d)
      reached_floor = true;
    if (reached_floor)
      r.max_rebound_m_s = std::max(r.max_rebound_m_s, -u);
    if (n % every == 0 || n == steps) {
      r.t_s.push_back(n * dt);
      r.gap_m.push_back(gap);
      r.u_m_s.push_back(u);
    }
    progress.update(n, n * dt);
    r.final_gap_m = gap;
    r.final_u_m_s = u;
  }
  r.steps = steps;
  r.u_max_rel_error = std::abs(r.u_max_m_s / r.u_max_experiment_m_s - 1.0);
  r.reynolds_simulated = rho_f * r.u_max_m_s * d / tc->fluid_viscosity;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.mlups = double(sim.lattice().cells()) * steps / r.wall_s * 1e-6;
  const auto& tm = sim.timers();
  for (std::size_t k = 0; k < tm.size(); ++k) {
    if (tm.name(k) == "fluid")
      r.time_fluid_s = tm.seconds(k);
    if (tm.name(k) == "ibm")
      r.time_ibm_s = tm.seconds(k);
    if (tm.name(k) == "particles")
      r.time_particles_s = tm.seconds(k);
  }
  if (cfg.log)
    tm.print(*cfg.log, r.wall_s);
  return r;
}

} // namespace lbmix::coupling
