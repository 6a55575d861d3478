#include "particles/lubrication.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace lbmix::particles {

double lubrication_magnitude(double mu, double a_i, double a_j, double s, double n_dot_du, double s0,
                             double s1) {
  if (s > s0)
    return 0.0;
  // a_i^2 a_j^2/(a_i + a_j)^2 = (a_i a_j/(a_i + a_j))^2, which tends to a_j^2 as a_i -> infinity.
  const double reduced = std::isinf(a_i) ? a_j : (std::isinf(a_j) ? a_i : a_i * a_j / (a_i + a_j));
  const double s_eff = std::max(s, s1);
  return 6.0 * std::numbers::pi * mu * reduced * reduced * (1.0 / s_eff - 1.0 / s0) * n_dot_du;
}

LubricationForces::LubricationForces(const LubricationParams& p) : p_(p) {
  if (!(p.viscosity >= 0.0))
    throw std::invalid_argument("LubricationParams: viscosity must be >= 0");
  if (!(p.s1_over_a > 0.0 && p.s0_over_a > p.s1_over_a))
    throw std::invalid_argument("LubricationParams: need 0 < s1_over_a < s0_over_a");
  if (!(p.reference_radius >= 0.0))
    throw std::invalid_argument("LubricationParams: reference_radius must be >= 0");
}

void LubricationForces::compute(const SphereSet& s, const Box& box, std::span<Eigen::Vector3d> force) {
  const std::size_t n = s.size();
  if (force.size() != n)
    throw std::invalid_argument("LubricationForces::compute: force needs one entry per sphere");
  std::fill(force.begin(), force.end(), Eigen::Vector3d::Zero());
  active_pairs_ = 0;
  active_walls_ = 0;
  if (n == 0)
    return;
  const bool fixed = p_.reference_radius > 0.0;
  const double a_cut = fixed ? p_.reference_radius : s.max_radius();
  ns_.build(s.position, s.radius, box, p_.s0_over_a * a_cut);
  const double mu = p_.viscosity;
  for (const auto& pr : ns_.pairs()) {
    const std::size_t i = pr.i;
    const std::size_t j = pr.j;
    const Eigen::Vector3d r = s.position[j] + NeighbourSearch::shift(pr, box) - s.position[i];
    const double d = r.norm();
    if (!(d > 0.0))
      continue;
    const double a = fixed ? p_.reference_radius : std::min(s.radius[i], s.radius[j]);
    const double gap = d - (s.radius[i] + s.radius[j]);
    const double s0 = p_.s0_over_a * a;
    if (gap > s0)
      continue;
    const Eigen::Vector3d nrm = r / d;
    const double f = lubrication_magnitude(mu, s.radius[i], s.radius[j], gap,
                                           nrm.dot(s.velocity[j] - s.velocity[i]), s0, p_.s1_over_a * a);
    force[i] += f * nrm;
    force[j] -= f * nrm;
    ++active_pairs_;
  }
  if (!p_.walls)
    return;
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < n; ++j) {
    const double aj = s.radius[j];
    const double a = fixed ? p_.reference_radius : aj;
    const double s0 = p_.s0_over_a * a;
    const double s1 = p_.s1_over_a * a;
    for (int k = 0; k < 3; ++k) {
      if (box.periodic[k])
        continue;
      // Lower wall: n = +e_k (wall toward sphere); upper wall: n = -e_k.
      const double gap_lo = s.position[j][k] - aj - box.lo[k];
      if (gap_lo <= s0) {
        const double f = lubrication_magnitude(mu, inf, aj, gap_lo, s.velocity[j][k], s0, s1);
        force[j][k] -= f;
        ++active_walls_;
      }
      const double gap_hi = box.hi[k] - (s.position[j][k] + aj);
      if (gap_hi <= s0) {
        const double f = lubrication_magnitude(mu, inf, aj, gap_hi, -s.velocity[j][k], s0, s1);
        force[j][k] += f;
        ++active_walls_;
      }
    }
  }
}

} // namespace lbmix::particles
