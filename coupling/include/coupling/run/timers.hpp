#pragma once
// Named per-substep wall-clock timers (style.md item 2: each substep of the time step timed;
// issue 5: the split printed at the end of every run and written to the JSON). Register the
// names once before the loop; inside it, start/stop by index (no string lookup, no allocation):
//
//   Timers timers;
//   const auto fluid = timers.add("fluid"), ibm = timers.add("ibm");
//   for (...) { { auto s = timers.scope(fluid); collide_stream(); } ... }
//   timers.print(std::cout, total_wall_s);  timers.to_json(json, total_wall_s);
//
// Timers are called from the serial part of the step (around the OpenMP regions), not inside
// parallel loops. A timer accumulates the wall time between start and stop and counts calls.
#include <chrono>
#include <cstddef>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

class FlatJson;

class Timers {
public:
  using Id = std::size_t;

  // Registers `name` (returns the existing id if already registered). Names become JSON keys
  // time_<name>_s, so use [a-z0-9_].
  Id add(std::string_view name);
  void start(Id id);
  void stop(Id id);
  // Adds `seconds` and one call to a timer without the clock (replayed or externally timed work).
  void accumulate(Id id, double seconds);

  // RAII start/stop.
  class Scope {
  public:
    Scope(Timers& t, Id id) : t_(t), id_(id) { t_.start(id_); }
    ~Scope() { t_.stop(id_); }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

  private:
    Timers& t_;
    Id id_;
  };
  Scope scope(Id id) { return Scope(*this, id); }

  std::size_t size() const { return entries_.size(); }
  const std::string& name(Id id) const { return entries_.at(id).name; }
  double seconds(Id id) const { return entries_.at(id).seconds; }
  long long calls(Id id) const { return entries_.at(id).calls; }
  // Sum over all timers.
  double total_seconds() const;

  // Table: name, seconds, calls, ms per call, fraction of `wall_total_s` (of the timers' sum if
  // wall_total_s <= 0), and an "other" row for the untimed rest of wall_total_s.
  void print(std::ostream& os, double wall_total_s = 0) const;
  // time_<name>_s and time_<name>_fraction for each timer, time_total_s, and time_other_s
  // when wall_total_s > 0 (fractions then are of wall_total_s).
  void to_json(FlatJson& json, double wall_total_s = 0) const;

private:
  struct Entry {
    std::string name;
    double seconds = 0;
    long long calls = 0;
    bool running = false;
    std::chrono::steady_clock::time_point since{};
  };
  std::vector<Entry> entries_;
};

} // namespace lbmix::coupling
