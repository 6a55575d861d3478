#pragma once
// The immersed-boundary library sees the fluid only through this view (design.md, dependency
// rule): extent, periodicity, spacing, and structure-of-arrays pointers to the velocity and the
// force density. `coupling/` points it at the lbm fields without copying; ibm knows nothing of LB.
//
// Grid conventions (those of lbm/): node (x, y, z), 0-based, sits at position (x, y, z)·spacing;
// linear index x + nx*(y + ny*z). A periodic axis has period n·spacing. A non-periodic face is a
// wall (half-way bounce-back) whose plane lies half a spacing outside the outermost node, at
// -0.5·spacing and (n - 0.5)·spacing; the kernels never put weight on nodes beyond those planes.
#include <array>
#include <cstddef>
#include <vector>

namespace lbmix::ibm {

using Vec3 = std::array<double, 3>;

// Non-owning view of a uniform grid's velocity (read, and corrected during multi-direct forcing)
// and force density per unit volume (added to). Real is float or double.
template <class Real>
struct GridView {
  std::array<int, 3> n{0, 0, 0};
  std::array<bool, 3> periodic{true, true, true};
  double spacing = 1.0;
  std::array<Real*, 3> u{nullptr, nullptr, nullptr};     // ux, uy, uz, each n[0]*n[1]*n[2] values
  std::array<Real*, 3> force{nullptr, nullptr, nullptr}; // fx, fy, fz, force per unit volume

  std::size_t size() const {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
  }
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(n[0]) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(n[1]) * z);
  }
  Vec3 node_position(int x, int y, int z) const { return {x * spacing, y * spacing, z * spacing}; }
};

// A plain owning grid for tests, benchmarks and stand-alone use; zero-initialised.
template <class Real>
class Grid {
public:
  Grid(std::array<int, 3> n, std::array<bool, 3> periodic, double spacing = 1.0);

  GridView<Real> view();
  std::size_t size() const { return u[0].size(); }

  std::array<int, 3> n;
  std::array<bool, 3> periodic;
  double spacing;
  std::array<std::vector<Real>, 3> u;
  std::array<std::vector<Real>, 3> force;
};

extern template class Grid<float>;
extern template class Grid<double>;

} // namespace lbmix::ibm
