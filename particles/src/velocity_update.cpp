#include "particles/velocity_update.hpp"

#include <initializer_list>
#include <stdexcept>
#include <string>

namespace lbmix::particles {

namespace {

void check_sizes(const SphereSet& s, std::initializer_list<std::size_t> sizes, const char* who) {
  for (std::size_t n : sizes)
    if (n != s.size())
      throw std::invalid_argument(std::string(who) + ": every per-sphere span needs one entry per sphere");
}

void check_previous(const SphereSet& s, const PreviousVelocities& p, const char* who) {
  check_sizes(s, {p.velocity.size(), p.angular_velocity.size()}, who);
}

} // namespace

// The expressions below are written in the order of the coupling's former inline update, so that the
// default path gives the same bits after the move into particles/.

void internal_momentum_update(SphereSet& s, double dt, double fluid_density, const Eigen::Vector3d& gravity,
                              std::span<const Eigen::Vector3d> force, std::span<const Eigen::Vector3d> torque,
                              std::span<const Eigen::Vector3d> internal_dp,
                              std::span<const Eigen::Vector3d> internal_dl, PreviousVelocities& previous) {
  check_sizes(s, {force.size(), torque.size(), internal_dp.size(), internal_dl.size()},
              "internal_momentum_update");
  check_previous(s, previous, "internal_momentum_update");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.mobile[i])
      continue;
    const double a = s.radius[i], v = sphere_volume(a);
    const double mp = s.density[i] * v, mf = fluid_density * v, ip = 0.4 * mp * a * a;
    const Eigen::Vector3d f = force[i] + (mp - mf) * gravity;
    previous.velocity[i] = s.velocity[i];
    previous.angular_velocity[i] = s.angular_velocity[i];
    s.velocity[i] += (dt * f + internal_dp[i]) / mp;
    s.angular_velocity[i] += (dt * torque[i] + internal_dl[i]) / ip;
  }
}

void split_derivative_update(SphereSet& s, double dt, double fluid_density, const Eigen::Vector3d& gravity,
                             std::span<const Eigen::Vector3d> force, std::span<const Eigen::Vector3d> torque,
                             PreviousVelocities& previous) {
  check_sizes(s, {force.size(), torque.size()}, "split_derivative_update");
  check_previous(s, previous, "split_derivative_update");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.mobile[i])
      continue;
    const double a = s.radius[i], v = sphere_volume(a);
    const double mp = s.density[i] * v, mf = fluid_density * v, ip = 0.4 * mp * a * a;
    const Eigen::Vector3d f = force[i] + (mp - mf) * gravity;
    Eigen::Vector3d& u = s.velocity[i];
    Eigen::Vector3d& w = s.angular_velocity[i];
    const Eigen::Vector3d du_old = u - previous.velocity[i], dw_old = w - previous.angular_velocity[i];
    previous.velocity[i] = u;
    previous.angular_velocity[i] = w;
    // I_f/I_p = m_f/m_p = rho_f/rho_p for the rotation.
    u += dt * f / mp + (mf / mp) * du_old;
    w += dt * torque[i] / ip + (fluid_density / s.density[i]) * dw_old;
  }
}

void rigid_internal_fluid_update(SphereSet& s, double dt, double fluid_density,
                                 const Eigen::Vector3d& gravity, std::span<const Eigen::Vector3d> force,
                                 std::span<const Eigen::Vector3d> torque, PreviousVelocities& previous) {
  check_sizes(s, {force.size(), torque.size()}, "rigid_internal_fluid_update");
  check_previous(s, previous, "rigid_internal_fluid_update");
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.mobile[i])
      continue;
    const double a = s.radius[i], v = sphere_volume(a);
    const double mp = s.density[i] * v, mf = fluid_density * v, ip = 0.4 * mp * a * a;
    const Eigen::Vector3d f = force[i] + (mp - mf) * gravity;
    previous.velocity[i] = s.velocity[i];
    previous.angular_velocity[i] = s.angular_velocity[i];
    s.velocity[i] += dt * f / (mp - mf);
    s.angular_velocity[i] += dt * torque[i] / (ip * (1.0 - fluid_density / s.density[i]));
  }
}

} // namespace lbmix::particles
