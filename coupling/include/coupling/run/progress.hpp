#pragma once
// The progress line of long runs (issue 5): step, simulated time, MLUPS and ETA, printed at
// most once per `min_interval_s` of wall time so that a tank run of 10^6 steps does not flood the
// terminal or a batch log. MLUPS = lattice-node updates per wall second / 10^6, the usual LB
// throughput figure, over the steps since the previous line (the current speed); the ETA uses
// the mean rate since the start.
#include <chrono>
#include <ostream>
#include <string>

namespace lbmix::coupling {

class Progress {
public:
  // `os` may be null (no output). `total_steps` is the run length, `nodes` the lattice nodes
  // updated per step. The clock starts now.
  Progress(std::ostream* os, long long total_steps, double nodes, double min_interval_s = 10.0);

  // Called every step (cheap: one clock read); prints a line if min_interval_s has passed since
  // the last one. `sim_time` is in the unit named by `time_unit` ("s" or "steps").
  void update(long long step, double sim_time, const char* time_unit = "s");
  // The same with an explicit wall time in seconds since construction (for tests and replays).
  // Returns whether a line was printed.
  bool update_at(long long step, double sim_time, double wall_s, const char* time_unit = "s");
  // Prints the final line (always) with the mean MLUPS over the whole run.
  void finish(long long step, double sim_time, const char* time_unit = "s");

  // The line update_at would print, without the rate limit.
  std::string line(long long step, double sim_time, double wall_s, const char* time_unit) const;
  double mean_mlups(long long step, double wall_s) const;

private:
  double wall_now() const;
  std::ostream* os_;
  long long total_;
  double nodes_;
  double min_interval_;
  std::chrono::steady_clock::time_point start_;
  double last_wall_ = 0;
  long long last_step_ = 0;
  long long first_step_ = -1;
};

// "1:02:03" for 3723 s; "--" for a negative or non-finite time.
std::string format_duration(double seconds);

} // namespace lbmix::coupling
