#include "coupling/scenarios/settling.hpp"

#include "coupling/errors.hpp"
#include "coupling/run/driver.hpp"
#include "coupling/run/progress.hpp"
#include "coupling/scenarios/radius_calibration.hpp"
#include "coupling/scenarios/reference.hpp"
#include "coupling/step/stages.hpp"

#include "ibm/sphere_surface.hpp"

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
// Per step: the gap to the floor and the settling velocity (u > 0 downward), their extremes and a
// sampled time series.
class SettlingRecorder final : public Observer {
public:
  SettlingRecorder(SettlingResult& r, const Units& units, double d, long long every, long long steps)
      : r_(r), units_(units), d_(d), every_(every), steps_(steps) {
    r_.min_gap_m = 1e300;
  }
  std::string name() const override { return "settling"; }
  ObserverAction on_step(SystemState& s, const StepReport&, const StepPhase& ph) override {
    if (ph.initial)
      return ObserverAction::Continue;
    const long long n = ph.step;
    const auto& p = s.spheres.position[0];
    const auto& v = s.spheres.velocity[0];
    const double floor_z = -0.5;
    const double gap = units_.length_si(p[2] - r_.radius - floor_z);
    const double u = -units_.velocity_si(v[2]);
    if (!std::isfinite(gap) || !std::isfinite(u))
      throw NumericalError(fmt::format("settling run diverged at step {}", n));
    r_.min_gap_m = std::min(r_.min_gap_m, gap);
    if (u > r_.u_max_m_s) {
      r_.u_max_m_s = u;
      r_.t_u_max_s = units_.time_si(double(n));
    }
    if (gap < 0.05 * d_)
      reached_floor_ = true;
    if (reached_floor_)
      r_.max_rebound_m_s = std::max(r_.max_rebound_m_s, -u);
    if (n % every_ == 0 || n == steps_) {
      r_.t_s.push_back(units_.time_si(double(n)));
      r_.gap_m.push_back(gap);
      r_.u_m_s.push_back(u);
    }
    r_.final_gap_m = gap;
    r_.final_u_m_s = u;
    return ObserverAction::Continue;
  }

private:
  SettlingResult& r_;
  const Units& units_;
  double d_;
  long long every_, steps_;
  bool reached_floor_ = false;
};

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
  for (int a = 0; a < 3; ++a)
    r.cells[a] = int(std::lround(reference::ten_cate_container[a] / dx));
  {
    SuspensionConfig probe;
    probe.lattice.size = r.cells;
    check_memory(probe, 1, std::size_t(ibm::sphere_marker_count(r.radius, probe.marker_spacing)));
  }
  if (cfg.input_radius)
    r.input_radius = *cfg.input_radius;
  else if (cfg.radius_offset)
    r.input_radius = r.radius - *cfg.radius_offset;
  else {
    // Calibrated at the case's own lattice viscosity (the offset a - a_g depends on it).
    RadiusCalibrationKey key;
    key.radius = r.radius;
    key.nu = r.nu_lattice;
    key.kernel = cfg.kernel;
    key.forcing_iterations = cfg.forcing_iterations;
    key.collision = cfg.collision;
    r.input_radius = calibrated_input_radius(key, cfg.log);
  }
  r.u_max_experiment_m_s = tc->u_max;
  r.reynolds = tc->reynolds;
  r.stokes = tc->stokes;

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
  SystemState state = make_state(sc, {s});
  TimeStep step = make_coupled_step(state);

  if (cfg.log) {
    units.print_table(*cfg.log, FlowScale{"d", d, "u_inf", tc->u_terminal});
    *cfg.log << fmt::format(
        "ten Cate {}: {} x {} x {} cells, a = {} (input radius {:.3f}), tau = {:.4f}, g = {:.3e}\n",
        cfg.case_name, r.cells[0], r.cells[1], r.cells[2], r.radius, r.input_radius, r.tau, -sc.gravity[2]);
    step.describe(*cfg.log);
  }
  const double end_time = cfg.end_time_s > 0 ? cfg.end_time_s : default_end_time(cfg.case_name);
  const long long steps = std::llround(end_time / dt);
  const long long every = std::max<long long>(1, steps / std::max(1, cfg.samples));
  SettlingRecorder rec(r, units, d, every, steps);
  DriverConfig dc;
  dc.steps = steps;
  dc.log = cfg.log;
  dc.progress_interval_s = 15;
  dc.sim_time = [dt](long long n) { return double(n) * dt; };
  dc.time_unit = "s";
  RunDriver driver(state, step, dc);
  driver.add(rec);
  const auto res = driver.run();
  if (res.status == RunStatus::Failed)
    throw NumericalError(res.message);
  if (res.status == RunStatus::Interrupted)
    throw NumericalError(fmt::format("interrupted by signal {} at step {}", res.signal, state.step));
  r.steps = state.step;
  r.u_max_rel_error = std::abs(r.u_max_m_s / r.u_max_experiment_m_s - 1.0);
  r.reynolds_simulated = rho_f * r.u_max_m_s * d / tc->fluid_viscosity;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.mlups = double(state.fluid->cells()) * double(r.steps) / r.wall_s * 1e-6;
  r.time_fluid_s = step.group_seconds("fluid");
  r.time_ibm_s = step.group_seconds("ibm");
  r.time_particles_s = step.group_seconds("particles");
  if (cfg.log)
    step.timers().print(*cfg.log, r.wall_s);
  return r;
}

} // namespace lbmix::coupling
