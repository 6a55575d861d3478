#pragma once
// The box the spheres live in: per axis a lower and upper bound, and either periodic (period
// hi - lo) or walled (both faces are plane walls at lo and hi). particles/ is unit-agnostic; the
// coupling passes the wall planes of the fluid grid (at -0.5 and n - 0.5 in lattice units, see the
// grid conventions of lbm/).
#include <Eigen/Core>

#include <array>
#include <cmath>

namespace lbmix::particles {

struct Box {
  Eigen::Vector3d lo{0.0, 0.0, 0.0};
  Eigen::Vector3d hi{1.0, 1.0, 1.0};
  std::array<bool, 3> periodic{false, false, false};

  double length(int axis) const { return hi[axis] - lo[axis]; }
  Eigen::Vector3d lengths() const { return hi - lo; }
  double volume() const { return length(0) * length(1) * length(2); }
  bool walled(int axis) const { return !periodic[axis]; }

  // Box with all faces walls, or all axes periodic.
  static Box walls(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return Box{lo, hi, {false, false, false}};
  }
  static Box periodic_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    return Box{lo, hi, {true, true, true}};
  }

  // Maps x into [lo, hi) along the periodic axes (walled axes untouched).
  Eigen::Vector3d wrap(Eigen::Vector3d x) const {
    for (int k = 0; k < 3; ++k) {
      if (!periodic[k])
        continue;
      const double L = length(k);
      double y = x[k] - lo[k];
      y -= L * std::floor(y / L);
      // floor of a value just below a multiple of L can leave y == L after rounding.
      if (y >= L)
        y -= L;
      x[k] = lo[k] + y;
    }
    return x;
  }
};

} // namespace lbmix::particles
