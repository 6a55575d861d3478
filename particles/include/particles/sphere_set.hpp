#pragma once
// Sphere state, one array per property (style.md #1): position, velocity, angular velocity,
// radius, density, a type tag (for statistics, e.g. the two kinds of a bidisperse bed) and a
// mobility flag. Double precision throughout. Polydisperse: every sphere has its own radius and
// density. Spheres are solid and homogeneous, so m = (4/3) pi rho a^3 and I = (2/5) m a^2.
//
// An immobile sphere (mobile == 0) has infinite mass and moment of inertia: forces and collisions
// do not change its velocity, but it still moves with the velocity it is given (fixed or driven
// spheres of `lbmix run`).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lbmix::particles {

class SphereSet {
public:
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Vector3d> velocity;
  std::vector<Eigen::Vector3d> angular_velocity;
  std::vector<double> radius;
  std::vector<double> density;
  std::vector<int> type;
  std::vector<std::uint8_t> mobile;

  std::size_t size() const { return position.size(); }
  void reserve(std::size_t n);
  // Appends one sphere and returns its index. Throws std::invalid_argument for a radius or density
  // that is not positive and finite.
  std::size_t add(const Eigen::Vector3d& x, double a, double rho, int type_tag = 0,
                  const Eigen::Vector3d& v = Eigen::Vector3d::Zero(),
                  const Eigen::Vector3d& w = Eigen::Vector3d::Zero(), bool is_mobile = true);

  double mass(std::size_t i) const;
  double moment_of_inertia(std::size_t i) const;
  // 1/m and 1/I, zero for an immobile sphere (infinite mass).
  double inverse_mass(std::size_t i) const { return mobile[i] ? 1.0 / mass(i) : 0.0; }
  double inverse_inertia(std::size_t i) const { return mobile[i] ? 1.0 / moment_of_inertia(i) : 0.0; }
  double max_radius() const;
  double min_radius() const;
};

// Diagnostics over the mobile spheres.
double kinetic_energy(const SphereSet& s); // translational + rotational
double translational_kinetic_energy(const SphereSet& s);
Eigen::Vector3d linear_momentum(const SphereSet& s);
// About the origin: sum m x × v + I w (positions as stored; do not use across a periodic wrap).
Eigen::Vector3d angular_momentum(const SphereSet& s);
double solid_volume(const SphereSet& s);

} // namespace lbmix::particles
