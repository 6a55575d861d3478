#include "coupling/scenarios/radius_calibration.hpp"

#include "coupling/errors.hpp"
#include "coupling/scenarios/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <sstream>
#include <string>

namespace lbmix::coupling {

namespace {

bool same(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

bool matches(const RadiusCalibrationKey& a, const RadiusCalibrationKey& b) {
  return same(a.radius, b.radius) && same(a.nu, b.nu) && a.kernel == b.kernel &&
         same(a.marker_spacing, b.marker_spacing) && a.forcing_iterations == b.forcing_iterations &&
         a.collision == b.collision;
}

struct Stored {
  RadiusCalibrationKey key;
  double input_radius;
};

// Measured with `lbmix calibrate --radius A --nu 0.003` (README validation table): box 4A, the
// default IB method (Roma3, 0.7 spacing, 3 sweeps, TRT).
const Stored kStored[] = {
    {{6.0, 0.003, ibm::Kernel::Roma3, 0.7, 3, lbm::CollisionKind::TRT}, 5.549},
    {{7.0, 0.003, ibm::Kernel::Roma3, 0.7, 3, lbm::CollisionKind::TRT}, 6.563},
};

std::string line_of(const RadiusCalibrationKey& k, double ag) {
  return fmt::format("{:.17g},{:.17g},{},{:.17g},{},{},{:.17g}", k.radius, k.nu, ibm::kernel_name(k.kernel),
                     k.marker_spacing, k.forcing_iterations, lbm::to_string(k.collision), ag);
}

} // namespace

std::filesystem::path calibration_cache_file() {
  if (const char* d = std::getenv("LBMIX_CACHE_DIR"); d && *d)
    return std::filesystem::path(d) / "calibrations.csv";
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return std::filesystem::path(x) / "lbmix" / "calibrations.csv";
  if (const char* h = std::getenv("HOME"); h && *h)
    return std::filesystem::path(h) / ".cache" / "lbmix" / "calibrations.csv";
  return std::filesystem::path(".lbmix_calibrations.csv");
}

double calibrated_input_radius(const RadiusCalibrationKey& key, std::ostream* log) {
  for (const auto& s : kStored)
    if (matches(s.key, key))
      return s.input_radius;
  const auto cache = calibration_cache_file();
  {
    std::ifstream in(cache);
    std::string line;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string f[7];
      for (auto& x : f)
        std::getline(ss, x, ',');
      try {
        RadiusCalibrationKey k{std::stod(f[0]), std::stod(f[1]), ibm::parse_kernel(f[2]),
                               std::stod(f[3]), std::stoi(f[4]), lbm::collision_from_string(f[5])};
        if (matches(k, key))
          return std::stod(f[6]);
      } catch (const std::exception&) {
        continue; // a foreign or damaged line: ignore it
      }
    }
  }
  CalibrationConfig cc;
  cc.target_radius = key.radius;
  cc.run.box = calibration_box(key.radius, 4);
  cc.run.nu = key.nu;
  cc.run.kernel = key.kernel;
  cc.run.marker_spacing = key.marker_spacing;
  cc.run.forcing_iterations = key.forcing_iterations;
  cc.run.collision = key.collision;
  cc.run.input_radius = 0; // start the secant iteration at a - 0.5
  if (log)
    *log << fmt::format(
                "calibrating the input radius for a = {} at nu = {:.6g} (box {}; once, then cached in {}) "
                "...",
                key.radius, key.nu, cc.run.box, cache.string())
         << std::endl; // flushed: a log in a file shows what the run is waiting for
  if (!(key.radius > 1.5))
    throw InputError(
        fmt::format("a sphere of radius {} has no input_radius and is too small to calibrate one "
                    "(accepted: radius > 1.5); give the sphere's input_radius",
                    key.radius));
  cc.run.log = log; // its iterations and a progress line every 10 s (a low viscosity takes long)
  double ag = 0;
  try {
    ag = calibrate(cc).input_radius;
  } catch (const NumericalError& e) {
    throw NumericalError(
        fmt::format("calibrating the input radius for a = {} at nu = {:.6g} failed: {}; give the sphere's "
                    "input_radius (a - a_g is about 0.5 or less) to run without the calibration",
                    key.radius, key.nu, e.what()));
  }
  std::error_code ec;
  std::filesystem::create_directories(cache.parent_path(), ec);
  std::ofstream out(cache, std::ios::app);
  out << line_of(key, ag) << '\n'; // a cache: a failed write only costs a later recalibration
  if (log)
    *log << fmt::format("  a_g = {:.5f} for a = {}\n", ag, key.radius);
  return ag;
}

} // namespace lbmix::coupling
