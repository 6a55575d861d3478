#include "coupling/step/time_step.hpp"

#include "coupling/io/checkpoint.hpp"

#include <fmt/format.h>

namespace lbmix::coupling {

void TimeStep::add(std::unique_ptr<Stage> stage) {
  timer_ids_.push_back(timers_.add(stage->info().name));
  stages_.push_back(std::move(stage));
}

const StepReport& TimeStep::advance(SystemState& state) {
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    auto scope = timers_.scope(timer_ids_[k]);
    stages_[k]->run(state, report_);
  }
  ++state.step;
  return report_;
}

void TimeStep::describe(std::ostream& os) const {
  os << fmt::format("  time step, {} stages in this order:\n", stages_.size());
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    const auto& in = stages_[k]->info();
    os << fmt::format("    {}. {:<16} [{}] reads: {}\n", k + 1, in.name, in.group, in.reads);
    os << fmt::format("       {:<16}  writes: {}\n", "", in.writes);
  }
}

double TimeStep::group_seconds(std::string_view group) const {
  double t = 0;
  for (std::size_t k = 0; k < stages_.size(); ++k)
    if (stages_[k]->info().group == group)
      t += timers_.seconds(timer_ids_[k]);
  return t;
}

void TimeStep::save(CheckpointWriter& w) const {
  for (const auto& s : stages_)
    s->save(w, "stage/" + s->info().name + "/");
}

void TimeStep::load(const CheckpointReader& r) {
  for (const auto& s : stages_)
    s->load(r, "stage/" + s->info().name + "/");
}

} // namespace lbmix::coupling
