#pragma once
// The one run driver (design.md "One time step: state, stages, driver"): every scenario (`run`,
// `settle`, `calibrate`, `tank`) is a setup function that builds a SystemState and a TimeStep,
// adds its observers and calls RunDriver::run(); there is no other time loop.
//
// Each step: TimeStep::advance -> the fluid stability check (every check_interval steps) ->
// every observer (in the order added) -> a checkpoint when due -> the progress line -> a pending
// SIGINT/SIGTERM (a checkpoint, then the run ends with status Interrupted). Before the first step
// of a new run the observers see the initial state (step 0); a resumed run starts after the
// checkpoint's step, whose output was written before the checkpoint.
//
// Failure handling: a non-finite or runaway state (NumericalError from a stage, or the fluid check)
// ends the run with status Failed; the last checkpoint on disk is a good one (a checkpoint is only
// written after the state passed the fluid check at that step) and is kept.
//
// Checkpoints hold the SystemState (step/state_checkpoint.hpp), the stages' own state, and each
// observer's (its running sums), plus an identity text: resume() refuses a checkpoint whose
// identity differs from the case's (another case, other physics), whose format is newer than this
// code reads, or that is not a complete checkpoint file (InputError, exit 2).
#include "coupling/run/progress.hpp"
#include "coupling/step/time_step.hpp"

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

class CheckpointWriter;
class CheckpointReader;

// Where a step stands for the observers.
struct StepPhase {
  long long step = 0;       // the state's step count
  bool initial = false;     // the state before the first step of a new run
  bool last = false;        // the last step of the run (the target step, or the stop)
  long long final_step = 0; // the run's target step
};

enum class ObserverAction { Continue, Stop };

// Something that looks at the state as the run goes: output, diagnostics, convergence tests.
class Observer {
public:
  virtual ~Observer() = default;
  virtual std::string name() const = 0; // [a-z_]: the checkpoint group of its state
  // Called after every step (and once for the initial state): cheap unless something is due.
  // Returning Stop ends the run after this step with status Stopped (a converged calibration).
  virtual ObserverAction on_step(SystemState& state, const StepReport& report, const StepPhase& phase) = 0;
  // Called once at the end (every status): final output, summaries.
  virtual void on_finish(SystemState&, const StepPhase&) {}
  virtual void save(CheckpointWriter&, const std::string& /*prefix*/) const {}
  virtual void load(const CheckpointReader&, const std::string& /*prefix*/) {}
};

// Failed: a numerical failure (exit 3); OutputFailed: writing the results or a checkpoint failed
// (disk full ...; exit 1), everything written before stays readable and the last good checkpoint
// is kept.
enum class RunStatus { Completed, Stopped, Interrupted, Failed, OutputFailed };
std::string_view
to_string(RunStatus s); // "ok", "stopped", "interrupted", "numerical_failure", "output_failed"

struct RunResult {
  RunStatus status = RunStatus::Completed;
  std::string message;     // the error of a failure
  int signal = 0;          // SIGINT or SIGTERM for Interrupted
  long long steps_run = 0; // steps taken by this run (after a resume: since the checkpoint)
  double wall_s = 0;
};

struct DriverConfig {
  long long steps = 0;                   // run until the state's step count reaches this
  std::filesystem::path checkpoint;      // checkpoint file; empty: no checkpoints
  long long checkpoint_interval = 0;     // steps between checkpoints (0: none by step count)
  double checkpoint_wall_interval_s = 0; // wall seconds between checkpoints (0: none by time)
  bool checkpoint_at_end = true;         // also at the end (so that a run can be extended)
  std::string identity;                  // what a checkpoint must match on resume (the case)
  // The stored identity as this build computes it (null: compared as stored): a checkpoint
  // written before a key left the identity (fluid.prefetch_bytes) still matches its case.
  std::function<std::string(const std::string&)> normalise_identity;
  long long check_interval = 50; // steps between fluid stability checks (0: none)
  double max_fluid_speed = 0.5;  // |u| above this is an instability
  std::ostream* log = nullptr;   // progress lines (null: silent)
  double progress_interval_s = 10;
  // Simulated time of a step for the progress line, and its unit.
  std::function<double(long long)> sim_time = [](long long step) { return double(step); };
  std::string time_unit = "steps";
  bool handle_signals = true; // SIGINT/SIGTERM: checkpoint, then stop
};

// Version of the checkpoint layout this code writes and reads.
inline constexpr long long checkpoint_format = 2;

class RunDriver {
public:
  // `state` and `step` must outlive the driver.
  RunDriver(SystemState& state, TimeStep& step, DriverConfig cfg);
  // Observers are called in the order added; they must outlive the driver.
  void add(Observer& o);
  // Restores the state, the stages' and the observers' state from a checkpoint; throws InputError
  // for a missing, truncated, foreign, newer-format or corrupt file (naming the file and why).
  // `verified`: the caller has run inspect_checkpoint on this file, which read its arrays against
  // their checksums; they are not read a second time (6 GB for the base tank).
  void resume(const std::filesystem::path& checkpoint, bool verified = false);
  bool resumed() const { return resumed_; }
  RunResult run();
  // Writes a checkpoint now (atomically: a temporary renamed over the file).
  void write_checkpoint();
  const DriverConfig& config() const { return cfg_; }
  DriverConfig& config() { return cfg_; }
  Timers& timers() { return timers_; }
  const Timers& timers() const { return timers_; }

private:
  void check_fluid() const;
  SystemState& state_;
  TimeStep& step_;
  DriverConfig cfg_;
  std::vector<Observer*> observers_;
  bool resumed_ = false;
  Timers timers_; // observers, checks and checkpoints (the stages time themselves)
  Timers::Id t_observe_ = 0, t_check_ = 0, t_checkpoint_ = 0;
};

// Checks that `checkpoint` is a complete checkpoint of this code's format whose identity is
// `identity` (the stored one through `normalise` where given: DriverConfig::normalise_identity),
// with every array matching its checksum, and returns its step. InputError (naming the file and
// why) for a missing, truncated, foreign, older- or newer-format or corrupt one.
long long inspect_checkpoint(const std::filesystem::path& checkpoint, const std::string& identity,
                             const std::function<std::string(const std::string&)>& normalise = {});

// Installs SIGINT/SIGTERM handlers that only set a flag while it lives (RAII), and sets SIGXFSZ
// to ignored so that a file-size limit turns into a failed write rather than a killed process.
class SignalGuard {
public:
  SignalGuard();
  ~SignalGuard();
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;
  static int pending(); // the signal received (0: none)
  static void clear();
};

} // namespace lbmix::coupling
