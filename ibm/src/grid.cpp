#include "ibm/grid_view.hpp"

#include <stdexcept>

namespace lbmix::ibm {

template <class Real>
Grid<Real>::Grid(std::array<int, 3> n_, std::array<bool, 3> periodic_, double spacing_)
    : n(n_), periodic(periodic_), spacing(spacing_) {
  if (n[0] < 1 || n[1] < 1 || n[2] < 1)
    throw std::invalid_argument("ibm::Grid: every extent must be >= 1");
  if (!(spacing > 0.0))
    throw std::invalid_argument("ibm::Grid: spacing must be > 0");
  const std::size_t count =
      static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
  for (int d = 0; d < 3; ++d) {
    u[d].assign(count, Real(0));
    force[d].assign(count, Real(0));
  }
}

template <class Real>
GridView<Real> Grid<Real>::view() {
  GridView<Real> v;
  v.n = n;
  v.periodic = periodic;
  v.spacing = spacing;
  for (int d = 0; d < 3; ++d) {
    v.u[d] = u[d].data();
    v.force[d] = force[d].data();
  }
  return v;
}

template class Grid<float>;
template class Grid<double>;

} // namespace lbmix::ibm
