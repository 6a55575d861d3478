#include "particles/sphere_set.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lbmix::particles {

void SphereSet::reserve(std::size_t n) {
  position.reserve(n);
  velocity.reserve(n);
  angular_velocity.reserve(n);
  radius.reserve(n);
  density.reserve(n);
  type.reserve(n);
  mobile.reserve(n);
}

std::size_t SphereSet::add(const Eigen::Vector3d& x, double a, double rho, int type_tag,
                           const Eigen::Vector3d& v, const Eigen::Vector3d& w, bool is_mobile) {
  if (!(a > 0.0) || !std::isfinite(a))
    throw std::invalid_argument("SphereSet::add: radius must be positive and finite");
  if (!(rho > 0.0) || !std::isfinite(rho))
    throw std::invalid_argument("SphereSet::add: density must be positive and finite");
  position.push_back(x);
  velocity.push_back(v);
  angular_velocity.push_back(w);
  radius.push_back(a);
  density.push_back(rho);
  type.push_back(type_tag);
  mobile.push_back(is_mobile ? 1 : 0);
  return position.size() - 1;
}

double SphereSet::mass(std::size_t i) const {
  const double a = radius[i];
  return density[i] * (4.0 / 3.0) * std::numbers::pi * a * a * a;
}

double SphereSet::moment_of_inertia(std::size_t i) const {
  return 0.4 * mass(i) * radius[i] * radius[i];
}

double SphereSet::max_radius() const {
  return radius.empty() ? 0.0 : *std::max_element(radius.begin(), radius.end());
}
double SphereSet::min_radius() const {
  return radius.empty() ? 0.0 : *std::min_element(radius.begin(), radius.end());
}

double translational_kinetic_energy(const SphereSet& s) {
  double e = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.mobile[i])
      e += 0.5 * s.mass(i) * s.velocity[i].squaredNorm();
  return e;
}

double kinetic_energy(const SphereSet& s) {
  double e = translational_kinetic_energy(s);
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.mobile[i])
      e += 0.5 * s.moment_of_inertia(i) * s.angular_velocity[i].squaredNorm();
  return e;
}

Eigen::Vector3d linear_momentum(const SphereSet& s) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.mobile[i])
      p += s.mass(i) * s.velocity[i];
  return p;
}

Eigen::Vector3d angular_momentum(const SphereSet& s) {
  Eigen::Vector3d l = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.mobile[i])
      l += s.mass(i) * s.position[i].cross(s.velocity[i]) + s.moment_of_inertia(i) * s.angular_velocity[i];
  return l;
}

double solid_volume(const SphereSet& s) {
  double v = 0.0;
  for (double a : s.radius)
    v += (4.0 / 3.0) * std::numbers::pi * a * a * a;
  return v;
}

} // namespace lbmix::particles
