#pragma once
// Velocity update from external force and torque per sphere (hydrodynamic + gravity - buoyancy +
// lubrication, summed by the caller). This is deliberately separate from the motion with
// collisions (hard_sphere_events.hpp): the coupling chooses the integrator of the resolved
// spheres (the paper uses an explicit split-derivative scheme); this explicit Euler update is the
// simple default and a reference for a replacement.
#include "particles/sphere_set.hpp"

#include <Eigen/Core>

#include <span>

namespace lbmix::particles {

// Explicit Euler: v += dt F/m, omega += dt T/I for every mobile sphere; immobile spheres untouched.
// Reads force[i], torque[i] (size N each; throws std::invalid_argument otherwise); writes
// velocity and angular_velocity.
void apply_forces(SphereSet& s, double dt, std::span<const Eigen::Vector3d> force,
                  std::span<const Eigen::Vector3d> torque);

// Adds the same acceleration g to every mobile sphere: v += dt g (gravity without buoyancy; the
// caller scales g by (1 - rho_f/rho_s) per sphere through apply_forces where buoyancy matters).
void apply_acceleration(SphereSet& s, double dt, const Eigen::Vector3d& g);

} // namespace lbmix::particles
