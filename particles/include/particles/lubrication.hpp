#pragma once
// Sub-grid lubrication, the paper's Eq. 3-4 (radial only; tangential terms are neglected as in the
// paper since they scale with ln(a/s) rather than a/s):
//   F_lub = 6 pi mu (a_i^2 a_j^2/(a_i + a_j)^2) (1/s - 1/s0) (n·Δu_ij)   for s1 < s <= s0,
//   s replaced by s1 for s <= s1 (saturation), F_lub = 0 for s > s0,
//   F_j = -F_lub n,  F_i = +F_lub n,
// with mu = rho nu the fluid's dynamic viscosity, n the unit vector from the centre of i to that
// of j, Δu_ij = u_j - u_i and s = |x_j - x_i| - (a_i + a_j) the surface gap. Approaching spheres
// (n·Δu < 0) are pushed apart, separating ones pulled together: the force opposes the relative
// normal motion. A sphere j near a plane wall is the limit a_i -> infinity, u_i = 0: the prefactor
// becomes a_j^2, n is the wall normal pointing into the box and s the gap to the wall plane.
// Lubrication acts on the box walls (non-periodic axes) and between spheres (periodic images too);
// not on the impeller (as in the paper).
//
// Range parameters s0 and s1 (paper: s0 = 0.2 a0, s1 = 2e-4 a0, a0 the base radius): with
// reference_radius > 0 they are s0_over_a * reference_radius etc. for every pair, exactly the
// paper's choice, and what the coupling should pass (a0). With reference_radius = 0 (the default)
// they scale with the smaller radius of the pair (the sphere's radius against a wall), which is the
// same for a monodisperse set and, in a bidisperse mix, keeps the active range of the smaller
// sphere (whose gap flow the grid resolves worst) at 0.2 of its own radius.
#include "particles/box.hpp"
#include "particles/neighbour_search.hpp"
#include "particles/sphere_set.hpp"

#include <Eigen/Core>

#include <span>

namespace lbmix::particles {

struct LubricationParams {
  double viscosity = 0.0;        // dynamic viscosity mu = rho nu of the fluid (must be >= 0)
  double s0_over_a = 0.2;        // switch-off gap
  double s1_over_a = 2e-4;       // saturation gap
  double reference_radius = 0.0; // a0 > 0: s0, s1 fixed for all pairs; 0: scale with the smaller radius
  bool walls = true;             // include the box walls
};

// The scalar F_lub of Eq. 4 for radii a_i, a_j (a_i = +infinity for a wall), gap s and
// n·Δu_ij, with the given s0, s1 (absolute). Zero for s > s0.
double lubrication_magnitude(double mu, double a_i, double a_j, double s, double n_dot_du, double s0,
                             double s1);

// Computes the lubrication force on every sphere from the current state and overwrites `force`
// (size N) with it. No torque (the force is radial). O(N) via the cell-list search kept inside.
class LubricationForces {
public:
  explicit LubricationForces(const LubricationParams& p);
  void compute(const SphereSet& s, const Box& box, std::span<Eigen::Vector3d> force);
  const LubricationParams& params() const { return p_; }
  // Number of sphere-sphere and sphere-wall interactions in range at the last compute().
  std::size_t active_pairs() const { return active_pairs_; }
  std::size_t active_walls() const { return active_walls_; }

private:
  LubricationParams p_;
  NeighbourSearch ns_;
  std::size_t active_pairs_ = 0;
  std::size_t active_walls_ = 0;
};

} // namespace lbmix::particles
