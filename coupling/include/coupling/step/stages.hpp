#pragma once
// The stages of the coupled step (time_step.hpp), each a documented kernel over the SystemState.
//
// Order (the paper, "Modeling Approach"; design.md):
//   1. fluid           reads: populations, force density, body poses, last step's supports;
//                      writes: populations, the coming supports (planned, IbSupports::next, and the
//                      mask), u* there, the force density reset to the body force in the last
//                      supports
//                      One fused collide-and-stream (lbm::Lattice::step) with the force density of
//                      the previous step (Guo forcing); walls by half-way bounce-back. With IB bodies
//                      the markers of the bodies other than spheres are posed (the spheres' supports
//                      follow from their centres) and the coming forcing's supports planned first, so
//                      that the step samples the velocity the following collision produces,
//                      u* = (sum c f + F_body)/rho (its post-collision momentum), at the support cells
//                      plane by plane while the planes are in cache (lbm::Lattice::VelocitySample),
//                      and resets the IB part of the force in the last supports row by row once the
//                      collision has used it (VelocitySample::reset): a forcing's force acts in the
//                      one fluid step after it (a stage list with two fluid stages before a forcing
//                      runs the second with the body force alone).
//   2. ib_forcing      reads: u* in the coming supports, body poses and velocities, last step's
//                      supports; writes: force density (body force + IB force in the supports),
//                      velocity in the supports, the other bodies' marker forces, the spheres' force
//                      and torque (each sphere's markers posed right before its forcing into its
//                      thread's scratch set, where the sweeps and its load read them from cache:
//                      SystemState::markers keeps the spheres' set-up poses), supports, no-slip error
//                      The planned supports become the current ones (without the fluid stage before
//                      it, it plans, resets the last supports' force and samples u* itself: the same
//                      values); the markers of every body are driven to the rigid surface velocity by
//                      multi-direct forcing (first the other bodies, the impeller, all their
//                      markers together on one dense block of their stencils' box, or by
//                      ibm::direct_forcing onto the grid where that box would exceed max(2^20,
//                      cells / 8) or 2^25 nodes;
//                      then each sphere on its own dense block, ibm/block_forcing.hpp; response
//                      1/rho).
//                      Driving u* rather than the collision's own velocity (half the force, response
//                      1/(2 rho)) avoids a neutral period-two mode in which the IB force alternates
//                      in sign (seen as a growing oscillation of free spheres).
//   3. body_loads      reads: the spheres' loads (from ib_forcing), the other bodies' marker forces
//                      and positions, velocity in the supports, body poses; writes: the other
//                      bodies' force and torque, per-sphere IB force and torque, the internal-fluid
//                      momentum P, L of every sphere (and P, L of the last step)
//                      F_b = -sum F_l dV_l, T_b = -sum (X_l - c) x F_l dV_l (ibm::body_loads; for a
//                      sphere ibm::body_load in ib_forcing, the same sums);
//                      P = rho_f sum phi u over the support box, phi = clamp(a + 1/2 - |x - c|, 0, 1).
//   4. particles       reads: sphere state, IB loads, P and L, gravity; writes: sphere velocities and
//                      positions, U^{n-1}, W^{n-1}, lubrication force, contact states
//                      Velocity update of free spheres with IB force and torque and (m_p - m_f) g
//                      (internal momentum, split derivative or rigid internal fluid: SystemState's
//                      integrator; particles/velocity_update.hpp) -> lubrication of every sphere-wall
//                      and sphere-sphere contact, one backward-Euler sweep after the update, its
//                      force recorded for fixed and driven spheres too (particles/implicit_
//                      lubrication.hpp; model "exact" or "paper", particles/near_contact.hpp) ->
//                      motion with hard-sphere events (e, mu) -> sphere-body contacts (the paper's
//                      impeller rule).
//   5. body_kinematics reads: sphere state, prescribed motions, step; writes: body poses
//
// Particle velocity update (the physics: particles/velocity_update.hpp). The IB force F_ib contains
// the rate of change of the momentum of the fluid inside the sphere, which a real solid does not
// have. Three updates are offered:
// - InternalMomentum (default; Breugem 2012, JCP 231:4469, Eq. 23-24; Kempe & Froehlich 2012): the
//   internal fluid's momentum P, L is measured on the grid (body_loads) and its increments are
//   handed to the kernel:
//     m_p (U^{n+1} - U^n)/dt = F_ib + (P^n - P^{n-1})/dt + (m_p - m_f) g,
//     I_p (W^{n+1} - W^n)/dt = T_ib + (L^n - L^{n-1})/dt.
//   It adds back exactly the impulse the IB put into the internal fluid, whatever the stiffness of
//   the forcing, and stays stable down to rho_p/rho_f ~ 0.3 (Breugem).
// - SplitDerivative (Feng & Michaelides 2009, Comput. Fluids 38:370; the paper's choice):
//     m_p (U^{n+1} - U^n)/dt - m_f (U^n - U^{n-1})/dt = F_ib + (m_p - m_f) g,
//   a lagged geometric series with ratio rho_f/rho_p < 1. Offered for comparison.
// - RigidInternalFluid (Uhlmann 2005): (m_p - m_f) dU/dt = F_ib + ...; unstable below ~1.2.
// The lubrication force is not in these sums: it is integrated implicitly right after them.
// Radii: markers sit on the input radius a_g; mass, buoyancy, collisions and lubrication use the
// hydrodynamic radius a (Ladd 1994; the paper: a = 6 from a_g = 5.52 at nu = 0.003).
#include "coupling/step/time_step.hpp"

#include <memory>

namespace lbmix::coupling {

std::unique_ptr<Stage> make_fluid_stage();
std::unique_ptr<Stage> make_ib_forcing_stage();
std::unique_ptr<Stage> make_body_loads_stage();
std::unique_ptr<Stage> make_particle_stage(const SystemState& state);
std::unique_ptr<Stage> make_body_kinematics_stage();

// The five stages above, in order, for `state`.
TimeStep make_coupled_step(const SystemState& state);

} // namespace lbmix::coupling
