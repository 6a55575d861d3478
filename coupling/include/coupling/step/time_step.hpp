#pragma once
// The time step as an ordered list of named stages (design.md; style.md #2: the step reads off one
// place, each substep timed and printed once at start-up). A stage documents what it reads and
// writes of the SystemState; TimeStep runs them in order, times each, and saves/loads the state a
// stage keeps from one step to the next (for bitwise restarts).
//
// The coupled step (make_coupled_step in stages.hpp) is:
//   fluid            collide and stream with the force density of the previous step
//   ib_forcing       multi-direct forcing of every body's markers at its current pose
//   body_loads       force and torque per body; internal-fluid momentum of the spheres
//   particles        velocity update -> implicit lubrication -> hard-sphere events -> body contacts
//   body_kinematics  new poses of the bodies (spheres from the particles, prescribed motions)
#include "coupling/run/timers.hpp"
#include "coupling/step/system_state.hpp"

#include "ibm/direct_forcing.hpp"
#include "particles/body_contact.hpp"
#include "particles/hard_sphere_events.hpp"

#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

class CheckpointWriter;
class CheckpointReader;

// What one step reports (diagnostics, not state).
struct StepReport {
  ibm::NoSlipError no_slip;            // after the last forcing sweep
  int forcing_iterations = 0;          // sweeps done
  particles::StepStats events;         // hard-sphere events
  particles::BodyContactStats contact; // sphere-body contacts (summed over contact bodies)
  // The IB forcing stage's time by part in its last step: the other bodies' (the impeller's)
  // global forcing in wall seconds; the spheres' parts in seconds summed over the threads (waits
  // for overlapping spheres before them, support gathered into the block, markers posed, sweeps,
  // scatter).
  struct IbParts {
    double other_bodies = 0, sphere_wait = 0, sphere_gather = 0, sphere_pose = 0, sphere_sweeps = 0,
           sphere_scatter = 0;
    IbParts& operator+=(const IbParts& o) {
      other_bodies += o.other_bodies;
      sphere_wait += o.sphere_wait;
      sphere_gather += o.sphere_gather;
      sphere_pose += o.sphere_pose;
      sphere_sweeps += o.sphere_sweeps;
      sphere_scatter += o.sphere_scatter;
      return *this;
    }
  } ib_parts;
};

struct StageInfo {
  std::string name;   // [a-z_]: also the timer and JSON key time_<name>_s
  std::string group;  // "fluid", "ibm" or "particles": the three parts of the step's cost
  std::string reads;  // of the SystemState
  std::string writes; // of the SystemState
};

class Stage {
public:
  virtual ~Stage() = default;
  virtual const StageInfo& info() const = 0;
  virtual void run(SystemState& state, StepReport& report) = 0;
  // State the stage keeps between steps (most keep none), under `prefix` in the checkpoint.
  virtual void save(CheckpointWriter&, const std::string& /*prefix*/) const {}
  virtual void load(const CheckpointReader&, const std::string& /*prefix*/) {}
};

class TimeStep {
public:
  void add(std::unique_ptr<Stage> stage);
  // One step: every stage in order, then state.step += 1. Returns the step's report.
  const StepReport& advance(SystemState& state);
  const StepReport& last_report() const { return report_; }
  std::size_t size() const { return stages_.size(); }
  const Stage& stage(std::size_t i) const { return *stages_[i]; }

  // The stage listing printed at start-up: one line per stage, "name: reads -> writes".
  void describe(std::ostream& os) const;
  Timers& timers() { return timers_; }
  const Timers& timers() const { return timers_; }
  // Seconds spent in the stages of `group` ("fluid", "ibm", "particles").
  double group_seconds(std::string_view group) const;

  void save(CheckpointWriter& w) const;
  void load(const CheckpointReader& r);

private:
  std::vector<std::unique_ptr<Stage>> stages_;
  std::vector<Timers::Id> timer_ids_;
  Timers timers_;
  StepReport report_;
};

} // namespace lbmix::coupling
