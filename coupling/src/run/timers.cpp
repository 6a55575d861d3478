#include "coupling/run/timers.hpp"

#include "coupling/io/flat_json.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <stdexcept>

namespace lbmix::coupling {

Timers::Id Timers::add(std::string_view name) {
  for (Id i = 0; i < entries_.size(); ++i)
    if (entries_[i].name == name)
      return i;
  entries_.push_back(Entry{std::string(name)});
  return entries_.size() - 1;
}

void Timers::start(Id id) {
  auto& e = entries_.at(id);
  if (e.running)
    throw std::logic_error(fmt::format("timer '{}' started twice", e.name));
  e.running = true;
  e.since = std::chrono::steady_clock::now();
}

void Timers::stop(Id id) {
  auto& e = entries_.at(id);
  if (!e.running)
    throw std::logic_error(fmt::format("timer '{}' stopped while not running", e.name));
  e.running = false;
  e.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - e.since).count();
  ++e.calls;
}

void Timers::accumulate(Id id, double seconds) {
  auto& e = entries_.at(id);
  e.seconds += seconds;
  ++e.calls;
}

double Timers::total_seconds() const {
  double s = 0;
  for (const auto& e : entries_)
    s += e.seconds;
  return s;
}

void Timers::print(std::ostream& os, double wall_total_s) const {
  const double total = wall_total_s > 0 ? wall_total_s : total_seconds();
  std::size_t w = 5;
  for (const auto& e : entries_)
    w = std::max(w, e.name.size());
  os << fmt::format("{:<{}}  {:>12}  {:>10}  {:>12}  {:>7}\n", "timer", w, "seconds", "calls", "ms/call",
                    "%");
  auto row = [&](const std::string& name, double s, long long calls) {
    os << fmt::format("{:<{}}  {:>12.4f}  {:>10}  {:>12.4f}  {:>7.2f}\n", name, w, s, calls,
                      calls > 0 ? 1e3 * s / static_cast<double>(calls) : 0.0,
                      total > 0 ? 100.0 * s / total : 0.0);
  };
  for (const auto& e : entries_)
    row(e.name, e.seconds, e.calls);
  if (wall_total_s > 0)
    row("other", std::max(0.0, wall_total_s - total_seconds()), 0);
  os << fmt::format("{:<{}}  {:>12.4f}\n", "total", w, total);
}

void Timers::to_json(FlatJson& json, double wall_total_s) const {
  const double total = wall_total_s > 0 ? wall_total_s : total_seconds();
  for (const auto& e : entries_) {
    json.set(fmt::format("time_{}_s", e.name), e.seconds);
    json.set(fmt::format("time_{}_fraction", e.name), total > 0 ? e.seconds / total : 0.0);
  }
  if (wall_total_s > 0)
    json.set("time_other_s", std::max(0.0, wall_total_s - total_seconds()));
  json.set("time_total_s", total);
}

} // namespace lbmix::coupling
