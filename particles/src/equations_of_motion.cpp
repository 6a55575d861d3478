#include "particles/equations_of_motion.hpp"

#include <stdexcept>

namespace lbmix::particles {

void apply_forces(SphereSet& s, double dt, std::span<const Eigen::Vector3d> force,
                  std::span<const Eigen::Vector3d> torque) {
  const std::size_t n = s.size();
  if (force.size() != n || torque.size() != n)
    throw std::invalid_argument("apply_forces: force and torque need one entry per sphere");
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.mobile[i])
      continue;
    s.velocity[i] += (dt / s.mass(i)) * force[i];
    s.angular_velocity[i] += (dt / s.moment_of_inertia(i)) * torque[i];
  }
}

void apply_acceleration(SphereSet& s, double dt, const Eigen::Vector3d& g) {
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.mobile[i])
      s.velocity[i] += dt * g;
}

} // namespace lbmix::particles
