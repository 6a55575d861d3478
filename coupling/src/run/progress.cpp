#include "coupling/run/progress.hpp"

#include <cmath>
#include <fmt/format.h>

namespace lbmix::coupling {

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0)
    return "--";
  const auto total = static_cast<long long>(std::llround(s));
  return fmt::format("{}:{:02d}:{:02d}", total / 3600, (total / 60) % 60, total % 60);
}

Progress::Progress(std::ostream* os, long long total_steps, double nodes, double min_interval_s)
    : os_(os), total_(total_steps), nodes_(nodes), min_interval_(min_interval_s),
      start_(std::chrono::steady_clock::now()) {}

double Progress::wall_now() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::mean_mlups(long long step, double wall_s) const {
  const long long done = step - (first_step_ < 0 ? 0 : first_step_);
  return wall_s > 0 ? nodes_ * static_cast<double>(done) / wall_s * 1e-6 : 0.0;
}

std::string Progress::line(long long step, double sim_time, double wall_s, const char* unit) const {
  const double dw = wall_s - last_wall_;
  const double mlups = dw > 0 ? nodes_ * static_cast<double>(step - last_step_) / dw * 1e-6 : 0.0;
  const long long base = first_step_ < 0 ? 0 : first_step_;
  const double rate = wall_s > 0 ? static_cast<double>(step - base) / wall_s : 0.0; // steps per s
  const double eta = rate > 0 ? static_cast<double>(total_ - step) / rate : -1.0;
  const double pct = total_ > 0 ? 100.0 * static_cast<double>(step) / static_cast<double>(total_) : 0.0;
  return fmt::format("step {}/{} ({:.1f} %)  t = {:.6g} {}  {:.2f} MLUPS  elapsed {}  ETA {}", step, total_,
                     pct, sim_time, unit, mlups, format_duration(wall_s), format_duration(eta));
}

bool Progress::update_at(long long step, double sim_time, double wall_s, const char* unit) {
  if (first_step_ < 0) {
    // The first call sets the reference: a restarted run starts counting from its first step.
    first_step_ = step;
    last_step_ = step;
    last_wall_ = wall_s;
    return false;
  }
  if (wall_s - last_wall_ < min_interval_)
    return false;
  if (os_ != nullptr)
    *os_ << line(step, sim_time, wall_s, unit) << '\n' << std::flush;
  last_wall_ = wall_s;
  last_step_ = step;
  return true;
}

void Progress::update(long long step, double sim_time, const char* unit) {
  update_at(step, sim_time, wall_now(), unit);
}

void Progress::finish(long long step, double sim_time, const char* unit) {
  const double w = wall_now();
  if (os_ != nullptr)
    *os_ << fmt::format("done: step {}  t = {:.6g} {}  wall {}  mean {:.2f} MLUPS", step, sim_time, unit,
                        format_duration(w), mean_mlups(step, w))
         << '\n'
         << std::flush;
}

} // namespace lbmix::coupling
