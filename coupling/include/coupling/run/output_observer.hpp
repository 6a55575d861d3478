#pragma once
// The observer that writes a run's state through RunOutput (io/output.hpp) at intervals:
//
//   /series/global          per output step: step, [t_s,] sphere and fluid kinetic energy, fluid
//                           mass, max fluid speed, no-slip error (max over the steps since the last
//                           row, rms of the last step), forcing sweeps, and the sphere-sphere and
//                           sphere-wall events since the last row
//   /series/sphere_<id>     (id zero-padded to six digits, for the first sphere_series_max spheres)
//                           per output step: step, [t_s,] position, velocity, angular velocity, IB
//                           force, IB torque, lubrication force
//   /spheres/<step>/...     every sphere: position [n x 3], radius, id, type, motion (codes 0 free,
//                           1 fixed, 2 driven), velocity, angular_velocity, ib_force, ib_torque,
//                           lubrication_force [n x 3]      -> spheres.xdmf
//   /<body>/<step>/...      markers of each non-sphere body (the impeller): position, velocity,
//                           force density                   -> <body>.xdmf (at body_interval)
//   /fields/slice_<a>/<step>/{velocity [nz][ny][nx][3], density}  the plane slice_index normal to
//                           slice_axis                      -> slice_<a>.xdmf
//   /fields/fluid/<step>    external link to fields/fluid_<step>.h5 with velocity and density
//                           (3-D, float32)                  -> fluid.xdmf
// Everything is in lattice units with a `units` attribute (and SI factors where [units] is given).
// One commit per output step (run.h5 replaced atomically).
#include "coupling/io/output.hpp"
#include "coupling/run/driver.hpp"

#include <optional>
#include <string>
#include <vector>

namespace lbmix::coupling {

struct OutputIntervals {
  long long output_interval = 100;  // sphere snapshots, global and per-sphere series (0: first and last)
  long long slice_interval = 100;   // 2-D slice (0: none)
  long long field_interval = 0;     // 3-D fields (0: none)
  long long body_interval = 0;      // markers of non-sphere bodies (0: none)
  int slice_axis = 1;               // normal of the slice: 0 = x, 1 = y, 2 = z
  int slice_index = 0;              // node index of the slice along slice_axis
  long long sphere_series_max = 64; // per-sphere series for up to this many spheres
};

class OutputObserver final : public Observer {
public:
  // `out` must outlive the observer.
  OutputObserver(RunOutput& out, OutputIntervals intervals);
  std::string name() const override { return "output"; }
  ObserverAction on_step(SystemState& s, const StepReport& r, const StepPhase& p) override;
  void on_finish(SystemState& s, const StepPhase& p) override;
  void save(CheckpointWriter& w, const std::string& prefix) const override;
  void load(const CheckpointReader& r, const std::string& prefix) override;

  // Figures of the last output step (for summaries).
  double fluid_kinetic_energy() const { return fluid_ke_; }
  double fluid_mass() const { return fluid_mass_; }
  double fluid_max_speed() const { return fluid_umax_; }

private:
  void measure_fluid(SystemState& s);
  void write_spheres(const SystemState& s);
  void write_global(const SystemState& s, const StepReport& r);
  void write_bodies(const SystemState& s);
  void write_slice(const SystemState& s);
  void write_fields(const SystemState& s);

  RunOutput& out_;
  OutputIntervals iv_;
  std::vector<double> rho_;
  // Gathered every step since the last row (checkpointed).
  double no_slip_max_ = 0;
  long long sphere_events_ = 0, wall_events_ = 0;
  long long last_written_ = -1;
  double fluid_ke_ = 0, fluid_mass_ = 0, fluid_umax_ = 0;
};

} // namespace lbmix::coupling
