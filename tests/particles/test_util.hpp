#pragma once
// Helpers shared by the particle tests.
#include "particles/box.hpp"
#include "particles/neighbour_search.hpp"
#include "particles/sphere_set.hpp"

#include <algorithm>
#include <cstddef>

namespace lbmix::particles::test {

// Largest overlap (over the smaller radius) between spheres and with walls, from a fresh search;
// negative when nothing touches.
inline double max_overlap(const SphereSet& s, const Box& box) {
  NeighbourSearch ns;
  ns.build(s.position, s.radius, box, 0.0);
  double worst = 0.0;
  for (const auto& p : ns.pairs()) {
    const double d = (s.position[p.j] + NeighbourSearch::shift(p, box) - s.position[p.i]).norm();
    worst = std::max(worst, (s.radius[p.i] + s.radius[p.j] - d) / std::min(s.radius[p.i], s.radius[p.j]));
  }
  for (std::size_t i = 0; i < s.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!box.periodic[k]) {
        worst = std::max(worst, (box.lo[k] + s.radius[i] - s.position[i][k]) / s.radius[i]);
        worst = std::max(worst, (s.position[i][k] + s.radius[i] - box.hi[k]) / s.radius[i]);
      }
  return worst;
}

} // namespace lbmix::particles::test
