#pragma once
// Nearest-neighbour distances of a marker template in O(N) with a cell list, for templates too large
// for the O(N²) nearest_neighbour_stats of sphere_surface.hpp (the impeller at L = 360 has some
// 60 000 markers). Setup and test use only.
#include "ibm/rigid_bodies.hpp"
#include "ibm/sphere_surface.hpp"

#include <vector>

namespace lbmix::ibm {

// Distance from each marker to its nearest other marker, exactly (the same values as the O(N²)
// search). Markers are binned in cubic cells of side c = 2 √(mean area weight) (about twice the
// spacing; the bounding box's size over the cube root of N if the weights are zero); the search
// widens ring by ring of cells until the best distance found is within the ring's radius, which
// proves that no farther cell can hold a nearer marker. Pre: at least two markers.
std::vector<double> nearest_neighbour_distances(const MarkerTemplate& t);

// Minimum, mean and maximum of a set of distances. Pre: not empty.
SpacingStats spacing_stats(const std::vector<double>& distances);

} // namespace lbmix::ibm
