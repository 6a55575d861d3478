#include "coupling/scenarios/calibration.hpp"

#include "coupling/errors.hpp"
#include "coupling/scenarios/reference.hpp"
#include "coupling/step/suspension.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>

namespace lbmix::coupling {

double hydrodynamic_radius(double drag, double U, double nu, int box) {
  // g(a) = 6 pi nu a U K(2a/N) - F increases monotonically with a: bisection.
  auto g = [&](double a) {
    return 6 * M_PI * nu * a * U * reference::sangani_acrivos_sc_drag(2 * a / box) - drag;
  };
  double lo = 1e-6, hi = 0.5 * box;
  if (g(lo) > 0 || g(hi) < 0)
    throw NumericalError(
        fmt::format("no hydrodynamic radius in (0, {}) matches drag {} at U = {}", hi, drag, U));
  for (int k = 0; k < 200 && hi - lo > 1e-13 * box; ++k) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

double drag_coefficient(const DragRunResult& r, double a, double nu) {
  return r.drag / (6 * M_PI * nu * a * r.superficial_velocity);
}

DragRunResult run_drag(const DragRunConfig& cfg) {
  if (cfg.box < 8 || cfg.box > 512)
    throw InputError(fmt::format("box = {}; accepted: 8 to 512 cells", cfg.box));
  if (!(cfg.input_radius > 1.0 && 2 * cfg.input_radius < cfg.box - 4))
    throw InputError(fmt::format("radius {} does not fit box {}; accepted: 1 < a_g < box/2 - 2",
                                 cfg.input_radius, cfg.box));
  const auto t0 = std::chrono::steady_clock::now();
  const int N = cfg.box;
  const double nu = cfg.nu;
  SuspensionConfig sc;
  sc.lattice.size = {N, N, N};
  sc.lattice.boundaries = lbm::Boundaries::all_periodic();
  sc.lattice.collision.kind = cfg.collision;
  sc.lattice.collision.tau = lbm::tau_from_viscosity(nu);
  sc.kernel = cfg.kernel;
  sc.marker_spacing = cfg.marker_spacing;
  sc.forcing_iterations = cfg.forcing_iterations;
  sc.lubrication = false;
  // Body force for the target particle Reynolds number, from the Sangani-Acrivos drag at a ~ a_g.
  const double a0 = cfg.input_radius;
  const double U_target = cfg.particle_reynolds * nu / (2 * a0);
  const double K0 = reference::sangani_acrivos_sc_drag(std::min(0.95, 2 * a0 / N));
  const double f = 6 * M_PI * nu * a0 * U_target * K0 / (double(N) * N * N);
  sc.body_force = {f, 0.0, 0.0};
  SphereInit s;
  s.position = {0.5 * (N - 1), 0.5 * (N - 1), 0.5 * (N - 1)};
  s.radius = s.input_radius = cfg.input_radius;
  s.density = 1.0;
  s.motion = SphereMotion::Fixed;
  Suspension sim(sc, {s});

  // Samples of U a quarter of the slowest viscous decay time apart; Aitken's delta-squared
  // extrapolation of three samples removes the dominant exponential transient.
  const long long interval = std::max<long long>(20, std::llround(N * N / (4 * M_PI * M_PI * nu) / 4));
  std::vector<double> u;
  double prev_extrap = NAN, extrap = NAN;
  DragRunResult r;
  const double cells = double(N) * N * N;
  while (r.steps < cfg.max_steps) {
    for (long long k = 0; k < interval; ++k)
      sim.step();
    r.steps += interval;
    u.push_back(sim.lattice().total_momentum()[0] / cells);
    if (!std::isfinite(u.back()))
      throw NumericalError("calibration run diverged (non-finite velocity)");
    if (u.size() >= 3) {
      const double u1 = u[u.size() - 3], u2 = u[u.size() - 2], u3 = u[u.size() - 1];
      const double d1 = u2 - u1, d2 = u3 - u2;
      const bool geometric = d1 != 0.0 && d2 / d1 > 0.0 && d2 / d1 < 0.95;
      extrap = geometric ? u3 - d2 * d2 / (d2 - d1) : u3;
      if (std::abs(d2) < cfg.tolerance * std::abs(u3) * 1e-3)
        extrap = u3; // converged directly
      if (cfg.log)
        *cfg.log << fmt::format("    step {:>8d}  U = {:.8e}  extrapolated {:.8e}\n", r.steps, u3, extrap);
      if (std::isfinite(prev_extrap) && std::abs(extrap - prev_extrap) < cfg.tolerance * std::abs(extrap))
        break;
      prev_extrap = extrap;
    }
  }
  r.superficial_velocity = extrap;
  r.drag = f * cells;
  r.drag_ib = sim.ib_force()[0][0];
  r.no_slip_error_max = sim.last_report().no_slip.max;
  r.hydrodynamic_radius = hydrodynamic_radius(r.drag, r.superficial_velocity, nu, N);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

CalibrationResult calibrate(const CalibrationConfig& cfg) {
  const auto t0 = std::chrono::steady_clock::now();
  CalibrationResult res;
  DragRunConfig run = cfg.run;
  const double A = cfg.target_radius;
  if (!(A > 1.5 && 2 * A < run.box - 4))
    throw InputError(
        fmt::format("--radius {} does not fit --box {}; accepted: 1.5 < radius < box/2 - 2", A, run.box));
  // Secant iteration on a(a_g) - A, starting from a_g = A - 0.5 and A - 0.3 (a - a_g is typically
  // half a lattice spacing or less: the paper).
  double ag_prev = run.input_radius > 0 ? run.input_radius : A - 0.5;
  run.input_radius = ag_prev;
  if (cfg.run.log)
    *cfg.run.log << fmt::format("  a_g = {:.5f} ...\n", ag_prev);
  DragRunResult r = run_drag(run);
  double a_prev = r.hydrodynamic_radius;
  double ag = ag_prev + (A - a_prev);
  res.iterations = 1;
  if (cfg.run.log)
    *cfg.run.log << fmt::format("  a_g = {:.5f} -> a = {:.5f}\n", ag_prev, a_prev);
  double a = a_prev;
  while (std::abs(a - A) > cfg.radius_tolerance && res.iterations < cfg.max_iterations) {
    run.input_radius = ag;
    r = run_drag(run);
    a = r.hydrodynamic_radius;
    ++res.iterations;
    if (cfg.run.log)
      *cfg.run.log << fmt::format("  a_g = {:.5f} -> a = {:.5f}\n", ag, a);
    const double slope = (a - a_prev) / (ag - ag_prev);
    ag_prev = ag;
    a_prev = a;
    ag += (A - a) / (std::isfinite(slope) && slope > 0.2 && slope < 5 ? slope : 1.0);
  }
  res.input_radius = ag_prev;
  res.hydrodynamic_radius = a;
  for (int box : cfg.check_boxes) {
    DragRunConfig c = run;
    c.box = box;
    c.input_radius = res.input_radius;
    if (cfg.run.log)
      *cfg.run.log << fmt::format("  drag check in box {} with a_g = {:.5f} ...\n", box, c.input_radius);
    const DragRunResult cr = run_drag(c);
    const double k = drag_coefficient(cr, A, c.nu);
    const double k_sa = reference::sangani_acrivos_sc_drag(2 * A / box);
    res.check_boxes.push_back(box);
    res.check_k.push_back(k);
    res.check_k_sa.push_back(k_sa);
    res.check_rel_error.push_back(std::abs(k / k_sa - 1));
    res.sa_drag_rel_error_max = std::max(res.sa_drag_rel_error_max, std::abs(k / k_sa - 1));
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

} // namespace lbmix::coupling
