#pragma once
// The case file of `lbmix run` (design.md "Who uses it"; issue 5): a box with per-face
// boundaries (periodic, no-slip wall, moving wall), a fluid body force, gravity on the spheres,
// and spheres that are free, fixed or driven, all in LATTICE units (dx = dt = rho_f = 1), with an
// optional [units] table that only adds SI values to the output. Every key, its default, unit
// and range is listed in validation/cases/reference.toml; the defaults of [fluid], [ibm] and
// [particles] are those of SuspensionConfig / lbm::LatticeConfig (read from them, not copied).
//
// read_case() reads and checks the whole case before anything runs: wrong type, out of range,
// unknown key (with file and line), tau <= 0.5, nu and tau both given, a periodic face paired
// with a wall, a wall velocity with a normal component or on a periodic face, a sphere
// overlapping a wall or another sphere (naming both), a fixed sphere given a velocity, a driven
// sphere that would run into a wall within the run. All problems come in one InputError.
#include "coupling/io/units.hpp"
#include "coupling/step/system_state.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

class ConfigReader;

// [run]: how long, and what is written when. Intervals are in time steps; 0 switches an output off.
struct RunControl {
  long long steps = 1000;            // time steps to run
  long long output_interval = 100;   // sphere snapshots, per-sphere and global series
  long long slice_interval = 100;    // 2-D velocity slice (default: output_interval)
  long long field_interval = 0;      // full 3-D velocity and density (float32); 0: none
  int slice_axis = 1;                // normal of the slice plane: 0 = x, 1 = y, 2 = z
  int slice_index = 0;               // node index of the plane along slice_axis (default: the middle)
  long long sphere_series_max = 64;  // per-sphere time series /series/sphere_<i> for up to this many
  double progress_interval_s = 10;   // wall seconds between progress lines
  double max_fluid_speed = 0.5;      // |u| above this is an instability (exit 3)
  long long check_interval = 50;     // time steps between fluid stability checks (0: at checkpoints only)
  long long checkpoint_interval = 0; // time steps between checkpoints (0: none by step count)
  double checkpoint_wall_interval_s = 1800; // wall seconds between checkpoints (0: none by time)
};

struct CaseConfig {
  SuspensionConfig suspension;
  std::vector<SphereInit> spheres;
  RunControl run;
  std::optional<Units> units; // from [units], if given: SI values in the output only
  std::string source;         // the case file (or source name)
  std::string resolved_toml;  // every key with its effective value (ConfigReader::resolved_toml)
};

// What a checkpoint of this case must match to be resumed: the resolved case without the keys that
// may change between a run and its continuation ([run] steps, checkpoint and progress intervals).
std::string case_identity(const std::string& resolved_toml);

// Reads the case from `reader` and calls reader.finish(): throws InputError listing every
// problem (unknown keys included). On return every value is checked.
CaseConfig read_case(ConfigReader& reader);
// Shorthands: from a file (InputError if missing or not TOML) or from text, with command-line
// overrides "key=value" applied first.
CaseConfig read_case_file(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
CaseConfig read_case_string(std::string_view toml_text, std::string source_name = "<string>",
                            const std::vector<std::string>& overrides = {});

// The relaxation times a case may give, tau in (0.5, max_tau], and the viscosities they are,
// nu = (tau - 1/2)/3 in (0, max_nu]: fluid.tau, fluid.nu, tank.nu.
inline constexpr double max_tau = 30.0;
inline constexpr double max_nu = (max_tau - 0.5) / 3.0;

// The sections shared with other scenarios' case files (the tank): [fluid] collision keys (not nu,
// tau or body_force), [ibm], [particles] (gravity only if with_gravity), [run] (with the defaults
// `def`; the slice index is checked against `size`).
void read_collision_section(ConfigReader& r, lbm::CollisionConfig& cc);
// fluid.prefetch_bytes: bytes ahead, 0 (none) to 65536, or "auto" (the default: tuned from the
// step's own timings, lbm/prefetch_tuner.hpp); the case reader's and the tank's.
void read_prefetch_key(ConfigReader& r, lbm::LatticeConfig& lc);
void read_ibm_section(ConfigReader& r, SuspensionConfig& sc);
void read_particle_section(ConfigReader& r, SuspensionConfig& sc, bool with_gravity);
void read_run_section(ConfigReader& r, RunControl& rc, const std::array<int, 3>& size, const RunControl& def);

// A problem found in a case: the key it concerns and the message.
struct CaseProblem {
  std::string key;
  std::string message;
};

// Sphere-wall and sphere-sphere overlaps of `spheres` in the box of `lattice` (walls at -1/2 and
// n - 1/2, periodic axes by the minimum image; a sphere must also not touch its own periodic
// image). Each problem names the sphere(s); the key is "spheres[i].position" (or .radius).
// O(N^2) pairs: run cases hold few spheres (3600 spheres are 6.5e6 pairs, well under a second).
std::vector<CaseProblem> sphere_overlaps(const lbm::LatticeConfig& lattice,
                                         const std::vector<SphereInit>& spheres);

// Name of a face ("x_minus", ..., "z_plus") in lbm::FaceId order.
std::string_view face_key(int face);

} // namespace lbmix::coupling
