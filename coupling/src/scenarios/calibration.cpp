#include "coupling/scenarios/calibration.hpp"

#include "coupling/errors.hpp"
#include "coupling/run/driver.hpp"
#include "coupling/scenarios/reference.hpp"
#include "coupling/step/stages.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <ostream>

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

namespace {

// Samples the superficial velocity U = (1/N^3) sum rho u every `interval` steps and stops the run
// once the steady state is known to `tolerance` (relative). The approach to it is dominated by one
// slow exponential mode (run_drag chooses the interval from it): successive differences of U shrink
// by a constant ratio r per sample, and Aitken's delta-squared extrapolation of three samples gives
// the limit. It is used whenever r has settled (two successive ratios within 10 % of 1 - r of each
// other), however close to 1 it is, so that a mode slower than estimated is still extrapolated;
// the run stops when two successive extrapolations agree to `tolerance`.
class DragConvergence final : public Observer {
public:
  DragConvergence(long long interval, double tolerance, double cells, std::ostream* log)
      : interval_(interval), tolerance_(tolerance), cells_(cells), log_(log) {}
  std::string name() const override { return "drag_convergence"; }
  ObserverAction on_step(SystemState& s, const StepReport&, const StepPhase& p) override {
    if (p.initial || p.step % interval_ != 0)
      return ObserverAction::Continue;
    u_.push_back(s.fluid->total_momentum()[0] / cells_);
    if (!std::isfinite(u_.back()))
      throw NumericalError("calibration run diverged (non-finite velocity)");
    if (u_.size() < 3) {
      if (log_) // every sample is a progress line (a slow case samples only every few thousand steps)
        *log_ << fmt::format("    step {:>8d}  U = {:.8e}", p.step, u_.back()) << std::endl;
      return ObserverAction::Continue;
    }
    const std::size_t k = u_.size();
    const double u1 = u_[k - 3], u2 = u_[k - 2], u3 = u_[k - 1];
    const double d1 = u2 - u1, d2 = u3 - u2;
    const double r = d1 != 0.0 ? d2 / d1 : NAN;
    const bool settled = std::isfinite(r) && std::isfinite(prev_ratio_) && r > 0.0 && r < 1.0 &&
                         std::abs(r - prev_ratio_) < 0.1 * (1.0 - r);
    prev_ratio_ = r;
    extrap_ = settled ? u3 - d2 * d2 / (d2 - d1) : u3;
    if (std::abs(d2) < tolerance_ * std::abs(u3) * 1e-3)
      extrap_ = u3; // converged directly
    if (log_)
      *log_ << fmt::format("    step {:>8d}  U = {:.8e}  ratio {:.5f}  extrapolated {:.8e}", p.step, u3, r,
                           extrap_)
            << std::endl;
    const bool done =
        std::isfinite(prev_extrap_) && std::abs(extrap_ - prev_extrap_) < tolerance_ * std::abs(extrap_);
    prev_extrap_ = extrap_;
    return done ? ObserverAction::Stop : ObserverAction::Continue;
  }
  double superficial_velocity() const { return extrap_; }

private:
  long long interval_;
  double tolerance_, cells_;
  std::ostream* log_;
  std::vector<double> u_;
  double prev_extrap_ = NAN, extrap_ = NAN, prev_ratio_ = NAN;
};

} // namespace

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
  SystemState state = make_state(sc, {s});
  TimeStep step = make_coupled_step(state);

  // Samples of U a quarter of the slowest relaxation time apart; Aitken's delta-squared
  // extrapolation of three samples removes the dominant exponential transient. Two times compete:
  // the box's slowest viscous mode, N^2/(4 pi^2 nu), and the Darcy relaxation of the mean flow
  // through the array, rho dU/dt = f - (6 pi mu a K/N^3) U, i.e. N^3/(6 pi nu a K), which is the
  // slower one for a sparse array at low viscosity (a = 7, nu = 0.003, box 35: 50 000 steps
  // against 10 300; measured 58 000).
  const double viscous_time = N * N / (4 * M_PI * M_PI * nu);
  const double darcy_time = double(N) * N * N / (6 * M_PI * nu * a0 * K0);
  const long long interval = std::max<long long>(20, std::llround(std::max(viscous_time, darcy_time) / 4));
  const double cells = double(N) * N * N;
  DragConvergence conv(interval, cfg.tolerance, cells, cfg.log);
  DriverConfig dc;
  dc.steps = (cfg.max_steps + interval - 1) / interval * interval;
  dc.log = cfg.log;
  dc.progress_interval_s = 10;
  if (cfg.log)
    *cfg.log << fmt::format(
                    "    box {}^3, a_g = {:.5f}: U sampled every {} steps, at most {} steps; a progress "
                    "line every {:.0f} s",
                    N, cfg.input_radius, interval, dc.steps, dc.progress_interval_s)
             << std::endl;
  dc.handle_signals = false;
  RunDriver driver(state, step, dc);
  driver.add(conv);
  const auto res = driver.run();
  if (res.status == RunStatus::Failed)
    throw NumericalError(res.message);
  DragRunResult r;
  r.steps = state.step;
  r.superficial_velocity = conv.superficial_velocity();
  r.drag = f * cells;
  r.drag_ib = state.ib_force[0][0];
  r.no_slip_error_max = step.last_report().no_slip.max;
  r.hydrodynamic_radius = hydrodynamic_radius(r.drag, r.superficial_velocity, nu, N);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

int smallest_calibration_box(double target_radius) {
  return std::max(int(std::floor(2 * target_radius)) + 5, 8);
}

int calibration_box(double target_radius, double edge_over_radius) {
  // ceil(2A) + 5: the smallest box, and one more where 2A is not whole (the inside calibration's rule).
  return std::max(
      {int(std::lround(edge_over_radius * target_radius)), int(std::ceil(2 * target_radius)) + 5, 8});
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
    *cfg.run.log << fmt::format("  a_g = {:.5f} ...", ag_prev) << std::endl;
  DragRunResult r = run_drag(run);
  double a_prev = r.hydrodynamic_radius;
  double ag = ag_prev + (A - a_prev);
  res.iterations = 1;
  if (cfg.run.log)
    *cfg.run.log << fmt::format("  a_g = {:.5f} -> a = {:.5f}", ag_prev, a_prev) << std::endl;
  double a = a_prev;
  while (std::abs(a - A) > cfg.radius_tolerance && res.iterations < cfg.max_iterations) {
    run.input_radius = ag;
    r = run_drag(run);
    a = r.hydrodynamic_radius;
    ++res.iterations;
    if (cfg.run.log)
      *cfg.run.log << fmt::format("  a_g = {:.5f} -> a = {:.5f}", ag, a) << std::endl;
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
      *cfg.run.log << fmt::format("  drag check in box {} with a_g = {:.5f} ...", box, c.input_radius)
                   << std::endl;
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
