#include "ibm/marker_spacing.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace lbmix::ibm {

std::vector<double> nearest_neighbour_distances(const MarkerTemplate& t) {
  const std::size_t n = t.size();
  if (n < 2)
    throw std::invalid_argument("ibm::nearest_neighbour_distances: needs at least two markers");
  Vec3 lo, hi;
  for (int d = 0; d < 3; ++d) {
    const auto [mn, mx] = std::minmax_element(t.position[d].begin(), t.position[d].end());
    lo[d] = *mn;
    hi[d] = *mx;
  }
  double area = 0.0;
  for (double a : t.area)
    area += a;
  double cell = area > 0.0 ? 2.0 * std::sqrt(area / n) : 0.0;
  if (!(cell > 0.0))
    cell = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) / std::cbrt(static_cast<double>(n));
  if (!(cell > 0.0)) // all markers coincide
    return std::vector<double>(n, 0.0);
  std::array<int, 3> nc;
  for (int d = 0; d < 3; ++d)
    nc[d] = std::max(1, static_cast<int>((hi[d] - lo[d]) / cell) + 1);
  auto cell_of = [&](std::size_t i, int d) {
    return std::min(nc[d] - 1, static_cast<int>((t.position[d][i] - lo[d]) / cell));
  };
  auto key = [&](int x, int y, int z) {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(nc[0]) * (y + static_cast<std::size_t>(nc[1]) * z);
  };
  // Counting sort of the markers by cell.
  const std::size_t ncell = static_cast<std::size_t>(nc[0]) * nc[1] * nc[2];
  std::vector<std::size_t> begin(ncell + 1, 0), order(n);
  std::vector<std::array<int, 3>> c(n);
  for (std::size_t i = 0; i < n; ++i) {
    c[i] = {cell_of(i, 0), cell_of(i, 1), cell_of(i, 2)};
    ++begin[key(c[i][0], c[i][1], c[i][2]) + 1];
  }
  for (std::size_t k = 0; k < ncell; ++k)
    begin[k + 1] += begin[k];
  {
    std::vector<std::size_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
      order[fill[key(c[i][0], c[i][1], c[i][2])]++] = i;
  }
  const int max_ring = std::max({nc[0], nc[1], nc[2]});
  std::vector<double> nearest(n);
  const auto ni = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(dynamic, 256)
  for (std::ptrdiff_t ii = 0; ii < ni; ++ii) {
    const auto i = static_cast<std::size_t>(ii);
    const double px = t.position[0][i], py = t.position[1][i], pz = t.position[2][i];
    double best = std::numeric_limits<double>::infinity();
    for (int r = 0; r <= max_ring; ++r) {
      // Cells at Chebyshev distance exactly r from the marker's cell.
      for (int z = c[i][2] - r; z <= c[i][2] + r; ++z) {
        if (z < 0 || z >= nc[2])
          continue;
        for (int y = c[i][1] - r; y <= c[i][1] + r; ++y) {
          if (y < 0 || y >= nc[1])
            continue;
          const bool face = std::abs(z - c[i][2]) == r || std::abs(y - c[i][1]) == r;
          for (int x = c[i][0] - r; x <= c[i][0] + r; x += (face || r == 0) ? 1 : 2 * r) {
            if (x < 0 || x >= nc[0])
              continue;
            const std::size_t k = key(x, y, z);
            for (std::size_t q = begin[k]; q < begin[k + 1]; ++q) {
              const std::size_t j = order[q];
              if (j == i)
                continue;
              const double dx = px - t.position[0][j], dy = py - t.position[1][j], dz = pz - t.position[2][j];
              best = std::min(best, dx * dx + dy * dy + dz * dz);
            }
          }
        }
      }
      // Every marker outside the cells searched so far is at least r cells' width away.
      if (best <= (r * cell) * (r * cell))
        break;
    }
    nearest[i] = std::sqrt(best);
  }
  return nearest;
}

SpacingStats spacing_stats(const std::vector<double>& distances) {
  if (distances.empty())
    throw std::invalid_argument("ibm::spacing_stats: no distances");
  SpacingStats s{distances[0], distances[0], 0.0};
  double sum = 0.0;
  for (double d : distances) {
    s.min = std::min(s.min, d);
    s.max = std::max(s.max, d);
    sum += d;
  }
  s.mean = sum / static_cast<double>(distances.size());
  return s;
}

} // namespace lbmix::ibm
