#pragma once
// Interpolation (grid → markers) and spreading (markers → grid) with one regularised delta kernel.
//
// With w_lx = h³ δ_h(x - X_l) (the product of the three axis weights of kernel.hpp):
//   interpolation  U_l  = Σ_x w_lx u(x)                         (Uhlmann 2005, interpolation)
//   spreading      f(x) += Σ_l w_lx F_l ΔV_l / h³,  ΔV_l = A_l h (Uhlmann 2005, spreading)
// so that Σ_l ΔV_l U_l·F_l = Σ_x h³ u(x)·f(x): the two are adjoint for every grid, near walls and
// across periodic faces included, because both use the very same weights.
//
// Spreading is race-free and its grid result independent of the thread count: markers are binned by
// the first node of their stencil into bricks of at least `kernel width` nodes per axis; a marker's
// support then lies in its own brick and the next one along each axis, so bricks are given 2×2×2 = 8
// colours (parity of the brick index per axis; on a periodic axis the brick count is made even) and
// bricks of one colour never touch the same node. Colours are processed in order, the bricks of one
// colour in parallel, the markers of a brick serially in ascending index. Every node therefore
// receives its contributions in one fixed order whatever the number of threads, and the spread grid
// is the same bits with 1 or N threads. The cost is one counting sort of the markers per pose
// (SpreadPlan::build) and 8 barriers per spread.
#include "ibm/grid_view.hpp"
#include "ibm/kernel.hpp"
#include "ibm/markers.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace lbmix::ibm {

// U_l for every marker, written to m.u_interp. Reads grid.u and m.position. Parallel over markers.
template <class Real>
void interpolate(const GridView<Real>& grid, Kernel kernel, MarkerSet& m);

// The binning of markers into coloured bricks. Build it after the markers move (once per pose);
// it stays valid while the positions and the grid extent do not change.
class SpreadPlan {
public:
  static constexpr int num_colours = 8;

  // Pre: brick ≥ kernel_width(kernel). Reads m.position only.
  void build(const std::array<int, 3>& n, const std::array<bool, 3>& periodic, double spacing, Kernel kernel,
             const MarkerSet& m, int brick = 16);

  Kernel kernel() const { return kernel_; }
  const std::array<int, 3>& extent() const { return n_; }
  std::size_t marker_count() const { return order_.size(); }
  std::span<const std::int32_t> bricks_of_colour(int c) const {
    return {colour_bricks_.data() + colour_begin_[c], colour_begin_[c + 1] - colour_begin_[c]};
  }
  std::span<const std::uint32_t> markers_of_brick(std::int32_t b) const {
    return {order_.data() + brick_begin_[b], brick_begin_[b + 1] - brick_begin_[b]};
  }
  std::array<int, 3> bricks_per_axis() const { return nb_; }

private:
  Kernel kernel_ = Kernel::Roma3;
  std::array<int, 3> n_{0, 0, 0};
  std::array<int, 3> nb_{0, 0, 0};
  std::vector<std::int32_t> key_;        // brick of each marker
  std::vector<std::size_t> brick_begin_; // markers of brick b: order_[brick_begin_[b] .. brick_begin_[b+1])
  std::vector<std::uint32_t> order_;     // marker indices sorted by brick, ascending within a brick
  std::vector<std::int32_t> colour_bricks_; // non-empty bricks grouped by colour
  std::array<std::size_t, num_colours + 1> colour_begin_{};
  std::vector<std::size_t> scratch_; // fill pointers of the counting sort
};

// Adds the spread of the marker force densities `source` (three arrays of m.size() values) to
// grid.force, scaled by `force_scale`, and adds `velocity_scale` times the same field to grid.u
// (the multi-direct velocity correction; pass 0 to leave u alone). Reads m.position, m.area.
// Pre: plan built for these positions, this grid extent and this kernel.
template <class Real>
void spread(const GridView<Real>& grid, const SpreadPlan& plan, const MarkerSet& m,
            const std::array<const double*, 3>& source, double force_scale = 1.0,
            double velocity_scale = 0.0);

extern template void interpolate<float>(const GridView<float>&, Kernel, MarkerSet&);
extern template void interpolate<double>(const GridView<double>&, Kernel, MarkerSet&);
extern template void spread<float>(const GridView<float>&, const SpreadPlan&, const MarkerSet&,
                                   const std::array<const double*, 3>&, double, double);
extern template void spread<double>(const GridView<double>&, const SpreadPlan&, const MarkerSet&,
                                    const std::array<const double*, 3>&, double, double);

} // namespace lbmix::ibm
