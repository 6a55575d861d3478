#include "ibm/sphere_surface.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace lbmix::ibm {

int sphere_marker_count(double radius, double spacing) {
  if (!(radius > 0.0) || !(spacing > 0.0))
    throw std::invalid_argument("ibm::sphere_markers: radius and spacing must be > 0");
  const double n = std::round(4.0 * std::numbers::pi * radius * radius / (spacing * spacing));
  return std::max(1, static_cast<int>(n));
}

MarkerTemplate sphere_markers(double radius, double spacing) {
  const int n = sphere_marker_count(radius, spacing);
  const double area = 4.0 * std::numbers::pi * radius * radius / n;
  const double golden_angle = std::numbers::pi * (3.0 - std::sqrt(5.0));
  MarkerTemplate t;
  for (int d = 0; d < 3; ++d)
    t.position[d].reserve(n);
  t.area.reserve(n);
  for (int i = 0; i < n; ++i) {
    // Equal-area bands in z (Archimedes: area is uniform in z), golden-angle azimuths.
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden_angle * i;
    t.add({radius * rho * std::cos(phi), radius * rho * std::sin(phi), radius * z}, area);
  }
  return t;
}

SpacingStats nearest_neighbour_stats(const MarkerTemplate& t) {
  const auto n = static_cast<std::ptrdiff_t>(t.size());
  if (n < 2)
    throw std::invalid_argument("ibm::nearest_neighbour_stats: needs at least two markers");
  std::vector<double> nearest(n);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    double best = std::numeric_limits<double>::infinity();
    for (std::ptrdiff_t j = 0; j < n; ++j) {
      if (j == i)
        continue;
      const double dx = t.position[0][i] - t.position[0][j];
      const double dy = t.position[1][i] - t.position[1][j];
      const double dz = t.position[2][i] - t.position[2][j];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    nearest[i] = std::sqrt(best);
  }
  SpacingStats s{nearest[0], nearest[0], 0.0};
  double sum = 0.0;
  for (double d : nearest) {
    s.min = std::min(s.min, d);
    s.max = std::max(s.max, d);
    sum += d;
  }
  s.mean = sum / static_cast<double>(n);
  return s;
}

} // namespace lbmix::ibm
