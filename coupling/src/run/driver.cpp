#include "coupling/run/driver.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"
#include "coupling/io/units.hpp"
#include "coupling/step/state_checkpoint.hpp"
#include "coupling/version.hpp"

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fmt/format.h>

namespace lbmix::coupling {

namespace {

volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_signal(int sig) {
  g_signal = sig;
}

// The first differing line of two texts (for the message of a foreign checkpoint).
std::string first_difference(const std::string& a, const std::string& b) {
  std::size_t pa = 0, pb = 0;
  while (pa < a.size() || pb < b.size()) {
    const auto ea = std::min(a.find('\n', pa), a.size()), eb = std::min(b.find('\n', pb), b.size());
    const std::string la = a.substr(pa, ea - pa), lb = b.substr(pb, eb - pb);
    if (la != lb)
      return fmt::format("checkpoint has '{}', this case has '{}'", la.empty() ? "(nothing)" : la,
                         lb.empty() ? "(nothing)" : lb);
    pa = ea + 1;
    pb = eb + 1;
  }
  return "no difference found";
}

} // namespace

std::string_view to_string(RunStatus s) {
  switch (s) {
  case RunStatus::Completed:
    return "ok";
  case RunStatus::Stopped:
    return "stopped";
  case RunStatus::Interrupted:
    return "interrupted";
  case RunStatus::Failed:
    return "numerical_failure";
  case RunStatus::OutputFailed:
    return "output_failed";
  }
  return "?";
}

SignalGuard::SignalGuard() {
  g_signal = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGXFSZ, SIG_IGN);
}

SignalGuard::~SignalGuard() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

int SignalGuard::pending() {
  return g_signal;
}

void SignalGuard::clear() {
  g_signal = 0;
}

RunDriver::RunDriver(SystemState& state, TimeStep& step, DriverConfig cfg)
    : state_(state), step_(step), cfg_(std::move(cfg)) {
  if (cfg_.checkpoint_interval < 0 || cfg_.check_interval < 0 || cfg_.steps < 0)
    throw InputError(
        fmt::format("run: steps = {}, checkpoint_interval = {}, check_interval = {}; accepted: >= 0",
                    cfg_.steps, cfg_.checkpoint_interval, cfg_.check_interval));
  t_observe_ = timers_.add("observers");
  t_check_ = timers_.add("stability_check");
  t_checkpoint_ = timers_.add("checkpoint");
}

void RunDriver::add(Observer& o) {
  observers_.push_back(&o);
}

void RunDriver::check_fluid() const {
  auto& lat = *state_.fluid;
  update_velocity_field(state_);
  const double *ux = lat.velocity(0), *uy = lat.velocity(1), *uz = lat.velocity(2);
  const std::ptrdiff_t cells = static_cast<std::ptrdiff_t>(lat.cells());
  double umax2 = 0.0;
  bool finite = true;
  // max and && are exact in any order: the result does not depend on the thread count.
#pragma omp parallel for reduction(max : umax2) reduction(&& : finite) schedule(static)
  for (std::ptrdiff_t i = 0; i < cells; ++i) {
    const double u2 = ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i];
    finite = finite && std::isfinite(u2);
    umax2 = std::max(umax2, u2);
  }
  if (!finite)
    throw NumericalError(
        fmt::format("the fluid has non-finite velocities at step {}: the run became unstable", state_.step));
  const double umax = std::sqrt(umax2);
  if (umax > cfg_.max_fluid_speed)
    throw NumericalError(
        fmt::format("the fluid speed reached {:.4g} at step {}, above run.max_fluid_speed = {} "
                    "(lattice Mach number {:.3g}): the run is unstable or under-resolved",
                    umax, state_.step, cfg_.max_fluid_speed, umax / lattice_sound_speed));
}

void RunDriver::write_checkpoint() {
  if (cfg_.checkpoint.empty())
    return;
  auto scope = timers_.scope(t_checkpoint_);
  try {
    CheckpointWriter w(cfg_.checkpoint);
    w.write_scalar("format", "lbmix checkpoint");
    w.write_scalar("format_version", checkpoint_format);
    w.write_scalar("code_version", version_string());
    w.write_scalar("identity", cfg_.identity);
    save_state(w, state_);
    step_.save(w);
    for (const auto* o : observers_)
      o->save(w, "observer/" + o->name() + "/");
    w.commit();
  } catch (const std::exception& e) {
    throw OutputError(
        fmt::format("writing the checkpoint '{}' at step {} failed ({}); the previous checkpoint is "
                    "kept",
                    cfg_.checkpoint.string(), state_.step, e.what()));
  }
}

namespace {

std::unique_ptr<CheckpointReader>
open_checkpoint(const std::filesystem::path& checkpoint, const std::string& identity,
                const std::function<std::string(const std::string&)>& normalise, long long& step,
                bool verify = true) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(checkpoint, ec))
    throw InputError(
        fmt::format("--resume: no checkpoint '{}' (a run writes it at run.checkpoint_interval, on "
                    "SIGINT/SIGTERM and at its end)",
                    checkpoint.string()));
  std::unique_ptr<CheckpointReader> r;
  try {
    r = std::make_unique<CheckpointReader>(checkpoint);
  } catch (const InputError&) {
    throw InputError(fmt::format("--resume: '{}' is not a readable checkpoint (truncated or not HDF5)",
                                 checkpoint.string()));
  }
  try {
    if (r->scalar_string("format") != "lbmix checkpoint")
      throw InputError("not an lbmix checkpoint");
    const long long v = r->scalar_int("format_version");
    if (v > checkpoint_format)
      throw InputError(fmt::format("written in checkpoint format {} by {}; this build ({}) reads format {} "
                                   "and older",
                                   v, r->scalar_string("code_version"), version_string(), checkpoint_format));
    if (v < checkpoint_format)
      throw InputError(fmt::format("written in the older checkpoint format {} (this lbmix reads {})", v,
                                   checkpoint_format));
    const std::string stored = r->scalar_string("identity");
    const std::string id = normalise ? normalise(stored) : stored;
    if (id != identity)
      throw InputError(
          fmt::format("it belongs to another case or other physics: {}", first_difference(id, identity)));
    step = r->scalar_int("step");
  } catch (const InputError& e) {
    throw InputError(fmt::format("--resume: checkpoint '{}' refused: {}", checkpoint.string(), e.what()));
  } catch (const std::exception& e) {
    throw InputError(
        fmt::format("--resume: checkpoint '{}' is incomplete or damaged: {}", checkpoint.string(), e.what()));
  }
  // Every array against its checksum (a read of the whole file), before the run's folder changes.
  if (verify)
    try {
      r->verify();
    } catch (const InputError& e) {
      throw InputError(fmt::format("--resume: {}", e.what()));
    } catch (const std::exception& e) {
      throw InputError(fmt::format("--resume: checkpoint '{}' is incomplete or damaged: {}",
                                   checkpoint.string(), e.what()));
    }
  return r;
}

} // namespace

long long inspect_checkpoint(const std::filesystem::path& checkpoint, const std::string& identity,
                             const std::function<std::string(const std::string&)>& normalise) {
  long long step = 0;
  open_checkpoint(checkpoint, identity, normalise, step);
  return step;
}

void RunDriver::resume(const std::filesystem::path& checkpoint, bool verified) {
  long long step = 0;
  const auto r = open_checkpoint(checkpoint, cfg_.identity, cfg_.normalise_identity, step, !verified);
  if (step > cfg_.steps)
    throw InputError(
        fmt::format("--resume: the checkpoint is at step {}, beyond run.steps = {}; raise it with "
                    "--set run.steps=N",
                    step, cfg_.steps));
  try {
    load_state(*r, state_);
    step_.load(*r);
    for (auto* o : observers_)
      o->load(*r, "observer/" + o->name() + "/");
  } catch (const std::exception& e) {
    throw InputError(
        fmt::format("--resume: checkpoint '{}' is incomplete or damaged: {}", checkpoint.string(), e.what()));
  }
  resumed_ = true;
}

RunResult RunDriver::run() {
  std::optional<SignalGuard> guard;
  if (cfg_.handle_signals)
    guard.emplace();
  RunResult res;
  const auto t0 = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const long long first = state_.step;
  Progress progress(cfg_.log, cfg_.steps, double(state_.fluid->cells()), cfg_.progress_interval_s);
  double last_checkpoint_wall = 0;
  StepPhase phase;
  phase.final_step = cfg_.steps;
  auto notify = [&](const StepReport& rep) {
    auto scope = timers_.scope(t_observe_);
    bool stop = false;
    for (auto* o : observers_)
      stop = (o->on_step(state_, rep, phase) == ObserverAction::Stop) || stop;
    return stop;
  };
  bool stopped = false;
  try {
    if (!resumed_) {
      phase.step = state_.step;
      phase.initial = true;
      phase.last = state_.step >= cfg_.steps;
      stopped = notify(step_.last_report());
      phase.initial = false;
    }
    while (!stopped && state_.step < cfg_.steps) {
      const StepReport* rep = nullptr;
      try {
        rep = &step_.advance(state_);
      } catch (const NumericalError&) {
        throw;
      } catch (const InputError&) {
        throw;
      } catch (const OutputError&) {
        throw;
      } catch (const std::runtime_error& e) {
        // The event scheme gives up (an event budget exceeded): a runaway state, not a bug.
        throw NumericalError(fmt::format("at step {}: {}", state_.step, e.what()));
      }
      phase.step = state_.step;
      phase.last = state_.step >= cfg_.steps;
      const bool checkpoint_due =
          !cfg_.checkpoint.empty() &&
          ((cfg_.checkpoint_interval > 0 && state_.step % cfg_.checkpoint_interval == 0) ||
           (cfg_.checkpoint_wall_interval_s > 0 &&
            wall() - last_checkpoint_wall >= cfg_.checkpoint_wall_interval_s) ||
           (phase.last && cfg_.checkpoint_at_end) || SignalGuard::pending() != 0);
      if ((cfg_.check_interval > 0 && state_.step % cfg_.check_interval == 0) || checkpoint_due ||
          phase.last) {
        auto scope = timers_.scope(t_check_);
        check_fluid();
      }
      stopped = notify(*rep);
      if (checkpoint_due || (stopped && cfg_.checkpoint_at_end)) {
        write_checkpoint();
        last_checkpoint_wall = wall();
      }
      progress.update(state_.step, cfg_.sim_time(state_.step), cfg_.time_unit.c_str());
      if (SignalGuard::pending() != 0) {
        res.status = RunStatus::Interrupted;
        res.signal = SignalGuard::pending();
        break;
      }
    }
    if (res.status != RunStatus::Interrupted)
      res.status = stopped ? RunStatus::Stopped : RunStatus::Completed;
  } catch (const NumericalError& e) {
    res.status = RunStatus::Failed;
    res.message = e.what();
  } catch (const OutputError& e) {
    res.status = RunStatus::OutputFailed;
    res.message = e.what();
  }
  res.steps_run = state_.step - first;
  res.wall_s = wall();
  phase.step = state_.step;
  phase.last = true;
  for (auto* o : observers_)
    try {
      o->on_finish(state_, phase);
    } catch (const OutputError& e) {
      if (res.status != RunStatus::OutputFailed) {
        res.status = RunStatus::OutputFailed;
        res.message = e.what();
      }
    }
  if (res.status == RunStatus::Completed || res.status == RunStatus::Stopped ||
      res.status == RunStatus::Interrupted)
    progress.finish(state_.step, cfg_.sim_time(state_.step), cfg_.time_unit.c_str());
  return res;
}

} // namespace lbmix::coupling
