#pragma once
// The input radius a_g that gives a sphere the hydrodynamic radius a at a lattice viscosity nu
// (Ladd 1994; the paper: a = 6 from a_g = 5.52 at nu = 0.003), for spheres whose case gives no
// input_radius. The offset a - a_g depends on nu (0.45 at nu = 0.003, 0.34 at nu = 0.117 for
// a = 8) and on the IB method (kernel, marker spacing, sweeps, collision operator), so it is looked
// up for exactly these, in this order:
//   1. the calibrations measured with this code and stored here (the README's validation table);
//   2. the user's cache, $LBMIX_CACHE_DIR/calibrations.csv (default $XDG_CACHE_HOME/lbmix, or
//      ~/.cache/lbmix), one line per calibration made on this machine;
//   3. a new calibration (lbmix calibrate without the drag check: a fixed sphere in a periodic box
//      of 4a, creeping flow), whose result is appended to the cache. At nu = 0.003 this takes a few
//      minutes on 2 cores, at ten Cate's viscosities seconds.
#include "ibm/kernel.hpp"
#include "lbm/config.hpp"

#include <filesystem>
#include <ostream>

namespace lbmix::coupling {

struct RadiusCalibrationKey {
  double radius = 6; // hydrodynamic radius a [dx]
  double nu = 0.003; // lattice viscosity
  ibm::Kernel kernel = ibm::Kernel::Roma3;
  double marker_spacing = 0.7;
  int forcing_iterations = 3;
  lbm::CollisionKind collision = lbm::CollisionKind::TRT;
};

// a_g for `key` (see above). `log` gets a line when a calibration has to be made.
double calibrated_input_radius(const RadiusCalibrationKey& key, std::ostream* log = nullptr);
// The cache file used by calibrated_input_radius.
std::filesystem::path calibration_cache_file();

} // namespace lbmix::coupling
