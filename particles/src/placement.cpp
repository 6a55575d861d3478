#include "particles/placement.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace lbmix::particles {

double Random::normal() {
  double u = uniform();
  while (u <= 0.0)
    u = uniform();
  const double v = uniform();
  return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * std::numbers::pi * v);
}

std::uint64_t Random::below(std::uint64_t n) {
  // Rejection sampling: exact uniformity for any n.
  const std::uint64_t limit = (~std::uint64_t{0} / n) * n;
  std::uint64_t r = engine_();
  while (r >= limit)
    r = engine_();
  return r % n;
}

std::vector<Eigen::Vector3d> random_sequential_addition(std::span<const double> radii, const Box& box,
                                                        const Eigen::Vector3d& region_lo,
                                                        const Eigen::Vector3d& region_hi, Random& rng,
                                                        double min_gap, int max_attempts) {
  double a_max = 0.0;
  for (double a : radii)
    a_max = std::max(a_max, a);
  const double reach = 2.0 * a_max + min_gap;
  int nc[3];
  double w[3];
  for (int k = 0; k < 3; ++k) {
    nc[k] = std::max(1, static_cast<int>(std::floor(box.length(k) / reach)));
    w[k] = box.length(k) / nc[k];
  }
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
  auto cell_of = [&](const Eigen::Vector3d& x, int k) {
    return std::clamp(static_cast<int>(std::floor((x[k] - box.lo[k]) / w[k])), 0, nc[k] - 1);
  };
  std::vector<Eigen::Vector3d> out;
  out.reserve(radii.size());
  for (std::size_t s = 0; s < radii.size(); ++s) {
    const double a = radii[s];
    Eigen::Vector3d lo = region_lo, hi = region_hi;
    for (int k = 0; k < 3; ++k) {
      if (!box.periodic[k]) {
        lo[k] = std::max(lo[k], box.lo[k] + a);
        hi[k] = std::min(hi[k], box.hi[k] - a);
      }
      if (!(hi[k] >= lo[k]))
        throw PlacementError("random_sequential_addition: sphere does not fit in the region");
    }
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts && !placed; ++attempt) {
      Eigen::Vector3d x;
      for (int k = 0; k < 3; ++k)
        x[k] = rng.uniform(lo[k], hi[k]);
      x = box.wrap(x);
      const int c[3] = {cell_of(x, 0), cell_of(x, 1), cell_of(x, 2)};
      bool clear = true;
      for (int oz = -1; oz <= 1 && clear; ++oz)
        for (int oy = -1; oy <= 1 && clear; ++oy)
          for (int ox = -1; ox <= 1 && clear; ++ox) {
            const int o[3] = {ox, oy, oz};
            int cc[3];
            Eigen::Vector3d shift = Eigen::Vector3d::Zero();
            bool skip = false;
            for (int k = 0; k < 3; ++k) {
              cc[k] = c[k] + o[k];
              if (cc[k] < 0 || cc[k] >= nc[k]) {
                if (!box.periodic[k] || nc[k] < 3) {
                  skip = true; // a periodic axis of < 3 cells is covered by the minimum image below
                  break;
                }
                shift[k] = cc[k] < 0 ? -box.length(k) : box.length(k);
                cc[k] = (cc[k] + nc[k]) % nc[k];
              }
            }
            if (skip)
              continue;
            for (std::uint32_t q : cells[static_cast<std::size_t>(cc[0] + nc[0] * (cc[1] + nc[1] * cc[2]))]) {
              Eigen::Vector3d r = out[q] + shift - x;
              for (int k = 0; k < 3; ++k)
                if (box.periodic[k] && nc[k] < 3)
                  r[k] -= box.length(k) * std::round(r[k] / box.length(k));
              const double d = a + radii[q] + min_gap;
              if (r.squaredNorm() < d * d) {
                clear = false;
                break;
              }
            }
          }
      if (!clear)
        continue;
      placed = true;
      cells[static_cast<std::size_t>(c[0] + nc[0] * (c[1] + nc[1] * c[2]))].push_back(
          static_cast<std::uint32_t>(out.size()));
      out.push_back(x);
    }
    if (!placed)
      throw PlacementError("random_sequential_addition: no place found for sphere " + std::to_string(s) +
                           " after " + std::to_string(max_attempts) + " attempts (region too full)");
  }
  return out;
}

} // namespace lbmix::particles
