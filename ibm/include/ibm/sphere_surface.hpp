#pragma once
// Sphere surface markers with near-uniform spacing.
//
// The paper (Derksen 2012, "Numerical procedure") places surface points about 0.7Δ apart. Here the
// spacing s fixes the area per marker: N = round(4πR²/s²) markers with equal area weight 4πR²/N,
// so a sphere of radius 6 with s = 0.7 has 923 markers. They lie on a Fibonacci (golden-angle)
// spiral (González 2010, Math. Geosci. 42:49): z_i = 1 - (2i + 1)/N, azimuth i·π(3 - √5), which is
// locally close to a hexagonal lattice; on such a lattice with area s² per point the nearest
// neighbour is at √(2/√3)·s ≈ 1.075 s. `nearest_neighbour_stats` reports what the spiral gives.
#include "ibm/rigid_bodies.hpp"

namespace lbmix::ibm {

// Body-frame template (centred on the origin) of a sphere. Pre: radius > 0, spacing > 0.
MarkerTemplate sphere_markers(double radius, double spacing);

// Number of markers sphere_markers(radius, spacing) gives: max(1, round(4πR²/s²)).
int sphere_marker_count(double radius, double spacing);

struct SpacingStats {
  double min = 0.0;  // smallest nearest-neighbour distance
  double max = 0.0;  // largest nearest-neighbour distance
  double mean = 0.0; // mean nearest-neighbour distance
};

// Nearest-neighbour distance statistics of a template's markers; O(N²), for setup and tests.
// Pre: at least two markers.
SpacingStats nearest_neighbour_stats(const MarkerTemplate& t);

} // namespace lbmix::ibm
