#include "ibm/transfer.hpp"

#include "transfer_impl.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace lbmix::ibm {

template <class Real>
void interpolate(const GridView<Real>& grid, Kernel kernel, MarkerSet& m) {
  detail::with_kernel(kernel, [&]<Kernel K>() { detail::interpolate_k<K>(grid, m); });
}

void SpreadPlan::build(const std::array<int, 3>& n, const std::array<bool, 3>& periodic, double spacing,
                       Kernel kernel, const MarkerSet& m, int brick) {
  if (brick < kernel_width(kernel))
    throw std::invalid_argument("ibm::SpreadPlan: brick size must be at least the kernel width");
  kernel_ = kernel;
  n_ = n;
  for (int d = 0; d < 3; ++d) {
    int nb = std::max(1, n[d] / brick);
    // Brick k's markers reach bricks k and k+1; on a periodic axis the last brick reaches brick 0,
    // which must have the other parity: make the count even.
    if (periodic[d] && nb > 1 && nb % 2 == 1)
      --nb;
    nb_[d] = nb;
  }
  const double hw = kernel_half_width(kernel);
  const double inv_h = 1.0 / spacing;
  const std::size_t count = m.size();
  key_.resize(count);
  const auto cnt = static_cast<std::ptrdiff_t>(count);
  const std::array<int, 3> nb = nb_;
#pragma omp parallel for schedule(static) if (cnt > parallel_min_markers)
  for (std::ptrdiff_t l = 0; l < cnt; ++l) {
    std::array<int, 3> b{};
    for (int d = 0; d < 3; ++d) {
      // The same first node as axis_stencil computes.
      int lo = static_cast<int>(std::floor(m.position[d][l] * inv_h - hw)) + 1;
      if (periodic[d]) {
        lo %= n[d];
        if (lo < 0)
          lo += n[d];
      } else {
        lo = std::clamp(lo, 0, n[d] - 1);
      }
      b[d] = std::min(lo / brick, nb[d] - 1);
    }
    key_[l] = b[0] + nb[0] * (b[1] + nb[1] * b[2]);
  }
  // Counting sort, stable: markers ascend within a brick.
  const std::size_t nbricks = static_cast<std::size_t>(nb[0]) * nb[1] * nb[2];
  brick_begin_.assign(nbricks + 1, 0);
  for (std::size_t l = 0; l < count; ++l)
    ++brick_begin_[key_[l] + 1];
  for (std::size_t b = 0; b < nbricks; ++b)
    brick_begin_[b + 1] += brick_begin_[b];
  order_.resize(count);
  {
    std::vector<std::size_t>& next = scratch_;
    next.assign(brick_begin_.begin(), brick_begin_.end() - 1);
    for (std::size_t l = 0; l < count; ++l)
      order_[next[key_[l]]++] = static_cast<std::uint32_t>(l);
  }
  // Non-empty bricks grouped by colour (parity of the brick index along each axis).
  colour_begin_.fill(0);
  colour_bricks_.clear();
  for (int c = 0; c < num_colours; ++c) {
    colour_begin_[c] = colour_bricks_.size();
    for (int bz = (c >> 2) & 1; bz < nb[2]; bz += 2)
      for (int by = (c >> 1) & 1; by < nb[1]; by += 2)
        for (int bx = c & 1; bx < nb[0]; bx += 2) {
          const std::int32_t b = bx + nb[0] * (by + nb[1] * bz);
          if (brick_begin_[b + 1] > brick_begin_[b])
            colour_bricks_.push_back(b);
        }
  }
  colour_begin_[num_colours] = colour_bricks_.size();
}

template <class Real>
void spread(const GridView<Real>& grid, const SpreadPlan& plan, const MarkerSet& m,
            const std::array<const double*, 3>& source, double force_scale, double velocity_scale) {
  if (plan.extent() != grid.n || plan.marker_count() != m.size())
    throw std::invalid_argument("ibm::spread: plan built for another grid or marker set");
  const auto src = [&source](std::uint32_t l) { return Vec3{source[0][l], source[1][l], source[2][l]}; };
  detail::with_kernel(plan.kernel(), [&]<Kernel K>() {
    detail::spread_k<K>(grid, plan, m, src, force_scale, velocity_scale);
  });
}

template void interpolate<float>(const GridView<float>&, Kernel, MarkerSet&);
template void interpolate<double>(const GridView<double>&, Kernel, MarkerSet&);
template void spread<float>(const GridView<float>&, const SpreadPlan&, const MarkerSet&,
                            const std::array<const double*, 3>&, double, double);
template void spread<double>(const GridView<double>&, const SpreadPlan&, const MarkerSet&,
                             const std::array<const double*, 3>&, double, double);

} // namespace lbmix::ibm
