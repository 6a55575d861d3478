#pragma once
// Lagrangian markers: one array per property (structure of arrays).
//
// Weights (Uhlmann 2005, JCP 209:448, §2.2): each marker l carries an area weight A_l (the share of
// the surface it represents); its volume weight is ΔV_l = A_l·h with h the grid spacing, so that
// the markers of a surface form a shell one spacing thick.
//
// Forces: `force` is the Lagrangian force density F_l (per unit volume, the same unit as the grid
// force density) that the markers exert on the fluid. Spreading adds f(x) = Σ_l F_l δ_h(x - X_l) ΔV_l
// to the grid; the force the fluid exerts on the body is -Σ_l F_l ΔV_l.
#include "ibm/grid_view.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lbmix::ibm {

// Below this many markers the IB loops run on one thread: an OpenMP region costs tens of
// microseconds (more on virtual machines, where a descheduled thread stalls every barrier), which
// exceeds the work of a few thousand markers. Results do not depend on it (the loops are
// deterministic for any thread count).
inline constexpr std::ptrdiff_t parallel_min_markers = 4096;
// The same for the direct forcing's interpolation and spreading over a whole marker set (the
// impeller's): a marker's transfer visits 27 scattered nodes and computes its kernel weights, some
// 50-70 ns, so two threads gain from about a thousand markers (the demo tank's impeller, 3 500).
inline constexpr std::ptrdiff_t parallel_min_transfer_markers = 1024;

struct MarkerSet {
  std::array<std::vector<double>, 3> position; // X_l, unwrapped (may lie outside a periodic box)
  std::array<std::vector<double>, 3> u_target; // surface velocity U_l the fluid is driven to
  std::array<std::vector<double>, 3> u_interp; // last interpolated fluid velocity at X_l
  std::array<std::vector<double>, 3> force;    // F_l, force density on the fluid, summed over iterations
  std::vector<double> area;                    // A_l
  std::vector<std::int32_t> body;              // owner body, or -1 for a free marker

  std::size_t size() const { return area.size(); }
  // Resizes every array; new entries are zero (body -1).
  void resize(std::size_t count);
  void clear() { resize(0); }
  // Appends one marker at rest target velocity `u`, zero force, and returns its index.
  std::size_t add(const Vec3& x, double a, const Vec3& u = {0.0, 0.0, 0.0}, std::int32_t owner = -1);
};

} // namespace lbmix::ibm
