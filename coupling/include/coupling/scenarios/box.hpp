#pragma once
// `lbmix run CASE.toml`: a box with per-face boundaries, a body force, gravity and free, fixed or
// driven spheres (scenarios/case_config.hpp), set up on the run driver (run/driver.hpp).
//
// run_case() builds the state first (so that an overlap, a bad lattice or a case too large for the
// memory throws InputError before any output exists), then opens the output folder (a new one,
// never overwriting unless asked; or, with resume, the folder of the run to continue, whose
// checkpoint must be of this case), writes config.toml, run.h5, the XDMF files and summary.json,
// and runs with a progress line, checkpoints (run.checkpoint_interval, run.checkpoint_wall_interval_s,
// at the end, on SIGINT/SIGTERM) and the fluid stability check (run.check_interval).
// Spheres without input_radius get the calibrated one at the case's viscosity
// (radius_calibration.hpp); lubrication's s0 and s1 scale with the smallest sphere radius (a0)
// unless particles.reference_radius is set.
#include "coupling/io/flat_json.hpp"
#include "coupling/io/output.hpp"
#include "coupling/io/output_folder.hpp"
#include "coupling/run/driver.hpp"
#include "coupling/run/output_observer.hpp"
#include "coupling/scenarios/case_config.hpp"

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <ostream>

namespace lbmix::coupling {

struct RunCaseOptions {
  std::filesystem::path output; // the output folder
  bool overwrite = false;       // allowed to replace an earlier run's results in it (kept in previous_run/)
  bool resume = false;          // continue the run in `output` from its checkpoint to run.steps
  std::ostream* log = nullptr;  // start-up lines, progress, timer table (null: silent)
  std::filesystem::path json;   // if not empty: a copy of summary.json (--json FILE), also on failure
};

struct RunCaseResult {
  FlatJson summary;
  RunResult run;
};

// Fills in what a case leaves to the code: calibrated input radii, the lubrication reference
// radius a0. Separate so that other scenarios (and tests) can use it.
void complete_case(CaseConfig& c, std::ostream* log);

// Runs the case; summary.json holds: status, steps, wall_s, mlups, cells, n_spheres, time_<stage>_s
// and time_<group>_s (fluid, ibm, particles), the final fluid and no-slip figures, and for up to 16
// spheres sphere<i>_{x,y,z,ux,uy,uz,wx,wy,wz,fx,fy,fz,tx,ty,tz} (plus _m_s velocities with [units]).
// Throws InputError (nothing written); a numerical failure returns status Failed after summary.json.
RunCaseResult run_case(const CaseConfig& c, const RunCaseOptions& options);

// The output of a run (run_case, run_tank): a new folder (refused if non-empty unless `overwrite`)
// with config.toml and run.h5 created with `attributes`, or for `resume` the run's own folder after
// its checkpoint was checked against `identity` and found at a step <= `steps` (otherwise
// InputError with `beyond(checkpoint step)` as the message; nothing in the folder changed).
struct RunFolder {
  std::optional<OutputFolder> folder;
  std::unique_ptr<RunOutput> out;
  std::filesystem::path checkpoint; // <folder>/checkpoint.h5
};
RunFolder open_run_folder(const std::filesystem::path& dir, bool resume, bool overwrite,
                          const std::string& identity, const std::string& resolved_toml, long long steps,
                          std::optional<Units> units,
                          const std::vector<std::pair<std::string, std::string>>& attributes,
                          const std::function<std::string(long long)>& beyond);

// The output intervals and the driver settings of a case's [run] section.
OutputIntervals output_intervals(const RunControl& run);
DriverConfig driver_config(const RunControl& run, const std::filesystem::path& checkpoint,
                           const std::string& identity, std::ostream* log);

// The run log's line naming the fluid step's software prefetch distances (tuned or fixed); not in
// summary.json, whose figures are the same for any machine and thread count but for the timings.
std::string prefetch_line(const lbm::Lattice<double>& lat);

// Summary figures every scenario writes: timers of the stages and the driver, MLUPS.
void add_timing_figures(FlatJson& json, const TimeStep& step, const RunDriver& driver, double cells,
                        const RunResult& r);

} // namespace lbmix::coupling
