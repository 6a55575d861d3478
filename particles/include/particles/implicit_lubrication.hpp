#pragma once
// Lubrication integrated implicitly (backward Euler), pair by pair, for sphere-wall and
// sphere-sphere contacts.
//
// Why implicit. The normal lubrication force of a contact is F_i = c (n·Δu) n on sphere i and -F_i on
// its partner j, with n the unit vector from i to j, Δu = u_j - u_i and c >= 0 the resistance
// coefficient (near_contact.hpp: paper Eq. 4 or the exact-solution correction). Explicitly, one step
// changes the relative normal velocity w = n·Δu by the factor 1 - c dt (1/m_i + 1/m_j): it reverses
// the approach once c dt (1/m_i + 1/m_j) > 1 and grows without bound beyond 2, the stability bound.
// At the saturation gap s1 = 2e-4 a of Eq. 4 two free spheres of the paper's base case (a = 6,
// nu = 0.003, rho_p/rho_f = 2.5) have 0.37; ten Cate's E4 fluid at a = 8 has 2.3; a sphere of a = 4,
// rho_p/rho_f = 1.16 at tau = 1 against a fixed one ~50 (and 1 already at s ~ 0.04): an explicit
// update throws such spheres off each other. Backward Euler on the pair,
//   w' = w / (1 + c dt (1/m_i + 1/m_j)),   u_i' = u_i + (J/m_i) n,   u_j' = u_j - (J/m_j) n,
//   J = c dt w'   (the impulse; F = J/dt = c w' the force, on i along n, on j against it),
// conserves the pair's momentum, only ever slows the relative normal motion (0 < w'/w <= 1 for any
// c >= 0: no sign reversal, no growth) and tends to the explicit update as c dt/m -> 0. The exact
// model's coefficient is negative where the grid over-resists (near_contact.hpp); then
// 1 < w'/w <= 2: c is limited so that c dt (1/m_i + 1/m_j) >= -1/2 (in practice ~ -1e-3: c < 0
// only occurs at low viscosity, where c dt/m is small; the resolved force it offsets damps more).
// Immobile spheres (fixed or driven) and walls have 1/m = 0: they keep their velocity, and the force
// they feel (the reaction) is recorded all the same. With both partners immobile, w' = w and the
// force is the plain c w (a driven sphere approaching a wall).
//
// The sweep. Contacts are taken one after the other in a fixed order: first the walls, for each
// sphere in index order (axes x, y, z, lower face then upper), then the sphere pairs in the order of
// the cell-list search (i < j, a deterministic serial traversal), each pair using the velocities
// left by the ones before (a Gauss-Seidel-like operator splitting, first order in dt like the rest
// of the step). The sweep is serial, so the result does not depend on the thread count (the pairs'
// coefficients, which depend on the positions only, are computed before it, in parallel from 4096
// listed pairs on). For a sphere alone against a wall it is the exact backward-Euler update (decay
// u/(1 + c dt/m)).
//
// Where in the step: after the explicit velocity update (gravity, hydrodynamic force), before the
// motion with collisions. Gravity and the fluid push a resting sphere onto its neighbour or the
// floor every step; applied after, the implicit lubrication acts on the velocity with which the
// sphere is about to move, i.e. the whole step is backward Euler in the lubrication term
// (u' = (u + dt F_other/m)/(1 + c dt/m)). Applied before, that push would reach the contact
// unresisted and end in a hard-sphere collision at every step.
//
// Reads: position, radius, density, mobile, velocity. Writes: velocity of mobile spheres; adds the
// lubrication force of every sphere to `force` (size N, not cleared).
// Pre: positions wrapped into the box along periodic axes (Box::wrap).
#include "particles/box.hpp"
#include "particles/near_contact.hpp"
#include "particles/neighbour_search.hpp"
#include "particles/sphere_set.hpp"

#include <Eigen/Core>

#include <span>
#include <vector>

namespace lbmix::particles {

struct ImplicitLubricationStats {
  std::size_t pair_contacts = 0; // sphere pairs in range at the last apply()
  std::size_t wall_contacts = 0;
  // Largest c dt (1/m_i + 1/m_j) among the contacts: above 2 an explicit update would be unstable.
  double max_explicit_number = 0.0;
};

class ImplicitLubrication {
public:
  // pairs: include sphere-sphere contacts (walls: the params' `walls`).
  ImplicitLubrication(const NearContactParams& p, bool pairs = true);
  // One backward-Euler sweep over dt (see above). Throws std::invalid_argument if force.size() != N.
  void apply(SphereSet& s, const Box& box, double dt, std::span<Eigen::Vector3d> force);
  const ImplicitLubricationStats& stats() const { return stats_; }
  const NearContactResistance& resistance() const { return resistance_; }

private:
  NearContactResistance resistance_;
  bool pairs_;
  NeighbourSearch ns_;
  std::vector<NearContactResistance> thread_resistance_; // threads 1, 2, ...: copies (their tables)
  std::vector<double> pair_coefficient_;                 // per listed pair (scratch)
  ImplicitLubricationStats stats_;
};

} // namespace lbmix::particles
