#pragma once
// Neighbour search by cell lists (linear in the number of spheres), periodic images included.
//
// build() finds every pair (i, j, image) whose surface gap |x_j + shift - x_i| - (a_i + a_j) is
// below `gap_cutoff`, where shift = image * L along the periodic axes (image in {-1, 0, 1}). Each
// pair is reported once, with i < j; on a periodic axis shorter than three cells the same two
// spheres may appear with different images, each a distinct periodic copy.
// Pre: positions inside the box along the periodic axes (Box::wrap) and a periodic length larger
// than 2 max radius + gap_cutoff, so that no sphere meets its own image (checked; throws
// std::invalid_argument). Walled axes may hold positions slightly outside (clamped into the cells).
// The storage is kept between calls: a build after the first allocates only when the set grows.
#include "particles/box.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace lbmix::particles {

struct NeighbourPair {
  std::uint32_t i = 0;
  std::uint32_t j = 0;
  std::array<std::int8_t, 3> image{0, 0, 0}; // sphere j is taken at x_j + image * L
};

class NeighbourSearch {
public:
  // cutoff: the gap below which a pair is kept (>= 0 counts touching pairs; negative gaps are overlaps).
  void build(std::span<const Eigen::Vector3d> x, std::span<const double> radius, const Box& box,
             double gap_cutoff);

  std::span<const NeighbourPair> pairs() const { return pairs_; }
  // The shift to add to x_j for pair p.
  static Eigen::Vector3d shift(const NeighbourPair& p, const Box& box) {
    return Eigen::Vector3d(p.image[0] * box.length(0), p.image[1] * box.length(1),
                           p.image[2] * box.length(2));
  }
  // Pair ids touching sphere i (both roles), in increasing pair id; valid until the next build.
  std::span<const std::uint32_t> pairs_of(std::size_t i) const {
    return {adjacency_.data() + adj_start_[i], adjacency_.data() + adj_start_[i + 1]};
  }
  std::array<int, 3> cells_per_axis() const { return n_cells_; }

private:
  std::vector<NeighbourPair> pairs_;
  std::vector<std::uint32_t> cell_of_;    // cell of each sphere
  std::vector<std::uint32_t> cell_start_; // CSR of spheres sorted by cell
  std::vector<std::uint32_t> sorted_;
  std::vector<std::uint32_t> adj_start_; // CSR of pair ids per sphere
  std::vector<std::uint32_t> adjacency_;
  std::vector<std::vector<NeighbourPair>> thread_pairs_; // per thread after the first, its range's pairs
  std::array<int, 3> n_cells_{1, 1, 1};
};

// Reference O(N^2) search over all pairs and all images in {-1, 0, 1}^3 on the periodic axes, for
// tests. Same output convention (i < j), sorted by (i, j, image).
std::vector<NeighbourPair> brute_force_pairs(std::span<const Eigen::Vector3d> x,
                                             std::span<const double> radius, const Box& box,
                                             double gap_cutoff);

} // namespace lbmix::particles
