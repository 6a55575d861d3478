#pragma once
// Velocity updates of resolved spheres (particle-resolved coupling, one step dt). The hydrodynamic
// force F_h that an immersed boundary measures is the reaction of the force that drives the fluid to
// the sphere's motion, inside the sphere too: it contains the rate of change of the momentum of the
// fluid inside the sphere, which a real solid does not have. The three kernels differ in how they
// add that momentum back. Each updates the mobile spheres only (immobile ones keep the velocity they
// are given) and leaves positions alone (hard_sphere_events.hpp moves them).
//
// Common notation: m_p = rho_p V, m_f = rho_f V, V = (4/3) pi a^3 (a the hydrodynamic radius),
// I_p = (2/5) m_p a^2, net gravity (m_p - m_f) g (gravity with buoyancy). Units are the caller's;
// the lattice coupling passes dt = 1, rho_f = 1. SphereSet::density is rho_p in the same units.
// Reads: radius, density, mobile, velocity, angular_velocity; writes: velocity, angular_velocity.
// Pre: the spans hold one entry per sphere (throws std::invalid_argument otherwise).
//
// 1. internal_momentum_update (Breugem 2012, JCP 231:4469, Eq. 23-24; Kempe & Froehlich 2012):
//      m_p (U^{n+1} - U^n)/dt = F_h + (P^n - P^{n-1})/dt + (m_p - m_f) g,
//      I_p (W^{n+1} - W^n)/dt = T_h + (L^n - L^{n-1})/dt,
//    with P, L the momentum and angular momentum of the fluid inside the sphere, measured on the grid
//    by the caller (rho_f sum phi u); the caller passes the increments dP = P^n - P^{n-1}, dL. It adds
//    back exactly the impulse the forcing put into the internal fluid and is stable down to
//    rho_p/rho_f ~ 0.3 (Breugem). A sphere at rest in fluid at rest under a constant force F gains
//    dt F/m_p per step (its internal fluid follows it rigidly, dP = m_f dU, which is what F_h
//    contains).
// 2. split_derivative_update (Feng & Michaelides 2009, Comput. Fluids 38:370; the paper's "explicit
//    split-derivative method", refs. 33-34) models that impulse as the change of a rigidly co-moving
//    internal fluid, taken one step late:
//      m_p (U^{n+1} - U^n)/dt - m_f (U^n - U^{n-1})/dt = F_h + (m_p - m_f) g,
//    so under a constant force from rest the increments form the geometric series
//    dU_k = (dt F/m_p) sum_{l<=k} (rho_f/rho_p)^l -> dt F/(m_p - m_f): stable for rho_p > rho_f.
//    Reads and writes U^{n-1}, W^{n-1} (`previous`, updated to U^n, W^n for every mobile sphere).
// 3. rigid_internal_fluid_update (Uhlmann 2005, JCP 209:448):
//      (m_p - m_f)(U^{n+1} - U^n)/dt = F_h + (m_p - m_f) g,
//    the internal fluid as a rigid body with the sphere; it divides by m_p - m_f and is unstable as
//    rho_p -> rho_f (below ~1.2). Kept to show why the other two are used.
#include "particles/sphere_set.hpp"

#include <Eigen/Core>

#include <numbers>
#include <span>
#include <vector>

namespace lbmix::particles {

// U^{n-1}, W^{n-1} of each sphere (the split derivative's history). Start it from the initial
// velocities (reset()), so that the first step has no history term.
struct PreviousVelocities {
  std::vector<Eigen::Vector3d> velocity;
  std::vector<Eigen::Vector3d> angular_velocity;
  void reset(const SphereSet& s) {
    velocity = s.velocity;
    angular_velocity = s.angular_velocity;
  }
};

// Volume (4/3) pi a^3 of a sphere of radius a (the one expression the kernels use for m_p and m_f).
inline double sphere_volume(double a) {
  return 4.0 / 3.0 * std::numbers::pi * a * a * a;
}

// Kernel 1 (Breugem). force/torque: F_h, T_h (plus any explicit non-gravity force the caller adds,
// e.g. explicit lubrication); internal_dp/dl: P^n - P^{n-1}, L^n - L^{n-1}.
// Also writes `previous` (U^n, W^n), so that the split derivative can take over.
void internal_momentum_update(SphereSet& s, double dt, double fluid_density, const Eigen::Vector3d& gravity,
                              std::span<const Eigen::Vector3d> force, std::span<const Eigen::Vector3d> torque,
                              std::span<const Eigen::Vector3d> internal_dp,
                              std::span<const Eigen::Vector3d> internal_dl, PreviousVelocities& previous);

// Kernel 2 (Feng & Michaelides). Reads and writes `previous`.
void split_derivative_update(SphereSet& s, double dt, double fluid_density, const Eigen::Vector3d& gravity,
                             std::span<const Eigen::Vector3d> force, std::span<const Eigen::Vector3d> torque,
                             PreviousVelocities& previous);

// Kernel 3 (Uhlmann). Pre: density > fluid_density for every mobile sphere (not checked: the
// caller's configuration check). Writes `previous`.
void rigid_internal_fluid_update(SphereSet& s, double dt, double fluid_density,
                                 const Eigen::Vector3d& gravity, std::span<const Eigen::Vector3d> force,
                                 std::span<const Eigen::Vector3d> torque, PreviousVelocities& previous);

} // namespace lbmix::particles
