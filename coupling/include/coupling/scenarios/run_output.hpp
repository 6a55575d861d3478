#pragma once
// Running a `lbmix run` case and writing what it produces (design.md "Interfaces the checks rely
// on"; issue 5). `SuspensionOutput` writes the state of a Suspension through RunOutput:
//
//   /series/global          one row per output step: step, t, [t_s,] sphere and fluid kinetic
//                           energy, fluid mass, max fluid speed, no-slip error (max over the steps
//                           since the last row, rms of the last step), forcing sweeps, and the
//                           sphere-sphere / sphere-wall events since the last row
//   /series/sphere_<i>      (i zero-padded, for the first run.sphere_series_max spheres) one row
//                           per output step: step, t, x, y, z, u, omega, IB force, IB torque,
//                           lubrication force (lattice units)
//   /spheres/<step>/...     every sphere: position, radius, velocity, angular_velocity, ib_force,
//                           ib_torque, lubrication_force, motion (0 free, 1 fixed, 2 driven)
//   /fields/slice_<a>/<step>/{velocity_x,y,z, density}   the plane run.slice_index normal to a
//   /fields/fluid/<step>/{velocity_x,y,z, density}       full 3-D fields at run.field_interval
// Fields are float32. run.xdmf indexes the fields and the spheres (as points) for ParaView.
//
// run_case() is the whole of `lbmix run` below the command line: it builds the Suspension first
// (so that an overlap or a bad lattice throws InputError before any output exists), then creates
// the output folder (never overwriting unless asked), writes config.toml, run.h5, run.xdmf and
// summary.json, and steps with a progress line. A non-finite or runaway state (sphere or fluid,
// checked every output step) throws NumericalError after summary.json records the failure.
#include "coupling/scenarios/case_config.hpp"
#include "coupling/io/flat_json.hpp"
#include "coupling/io/output.hpp"
#include "coupling/step/suspension.hpp"

#include <filesystem>
#include <ostream>
#include <vector>

namespace lbmix::coupling {

// Fluid diagnostics of one output step (lattice units).
struct FluidState {
  double kinetic_energy = 0; // sum of rho u^2 / 2
  double mass = 0;           // sum of rho
  double max_speed = 0;      // max |u| over the nodes
};

// Per-step figures gathered between two output steps.
struct IntervalStats {
  double no_slip_max = 0;
  long long sphere_events = 0;
  long long wall_events = 0;
  void add(const StepReport& r);
  void reset() { *this = IntervalStats{}; }
};

class SuspensionOutput {
public:
  // `out` must outlive this object.
  SuspensionOutput(RunOutput& out, const CaseConfig& c);

  // Fills the lattice's velocity (and, if fields or slices are written, the density) from the
  // populations and measures the fluid. Throws NumericalError if a value is not finite or the
  // speed exceeds run.max_fluid_speed. Call before write_slice / write_fields of the same step.
  FluidState measure_fluid(Suspension& s);
  // Writes the rows and snapshots of output step s.time() described above.
  void write_spheres(const Suspension& s);
  void write_global(const Suspension& s, const IntervalStats& stats, const FluidState& fluid);
  void write_slice(const Suspension& s);
  void write_fields(const Suspension& s);

private:
  double time_si(long long step) const;
  RunOutput& out_;
  const CaseConfig& case_;
  std::vector<double> rho_; // density of every node (only if fields or slices are written)
  std::vector<double> buf_[6];
};

struct RunCaseOptions {
  std::filesystem::path output; // the output folder
  bool overwrite = false;       // allowed to replace the files of an earlier run in it
  std::ostream* log = nullptr;  // start-up lines, progress, timer table (null: silent)
  std::filesystem::path json;   // if not empty: a copy of summary.json (--json FILE), also on failure
};

// Runs the case and returns the flat figures that summary.json holds: steps, wall_s, mlups,
// cells, n_spheres, time_<substep>_s (Timers::to_json), final fluid and no-slip figures, and for
// up to 16 spheres sphere<i>_{x,y,z,ux,uy,uz,wx,wy,wz,fx,fy,fz} (plus _m_s velocities with
// [units]). Throws InputError (nothing written) or NumericalError (after summary.json).
FlatJson run_case(const CaseConfig& c, const RunCaseOptions& options);

} // namespace lbmix::coupling
