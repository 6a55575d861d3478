#include "particles/collision_model.hpp"

#include <cmath>

namespace lbmix::particles {

ContactOutcome collide(const CollisionModel& model, const Eigen::Vector3d& n, ContactBody b1,
                       ContactBody b2) {
  const double inv_sum = b1.inv_mass + b2.inv_mass;
  if (!(inv_sum > 0.0))
    return ContactOutcome::None;
  const Eigen::Vector3d G = b1.v - b2.v + (b1.radius * b1.w + b2.radius * b2.w).cross(n);
  const double gn = G.dot(n);
  if (!(gn > 0.0))
    return ContactOutcome::None;
  const double w1 = b1.inv_mass / inv_sum; // m_2/(m_1 + m_2)
  const double w2 = b2.inv_mass / inv_sum; // m_1/(m_1 + m_2)
  const double e = model.restitution;
  const Eigen::Vector3d Gt = G - gn * n;
  const double gt = Gt.norm();
  if (gt <= 3.5 * model.friction * (1.0 + e) * gn) {
    const Eigen::Vector3d J = (1.0 + e) * gn * n + (2.0 / 7.0) * Gt;
    const Eigen::Vector3d nxGt = n.cross(Gt);
    b1.v -= w1 * J;
    b2.v += w2 * J;
    if (w1 > 0.0)
      b1.w -= (5.0 / (7.0 * b1.radius)) * w1 * nxGt;
    if (w2 > 0.0)
      b2.w -= (5.0 / (7.0 * b2.radius)) * w2 * nxGt;
    return ContactOutcome::Sticking;
  }
  // gt > 0 here, since the sticking branch takes gt == 0.
  const Eigen::Vector3d t = Gt / gt;
  const double jn = (1.0 + e) * gn;
  const Eigen::Vector3d J = jn * (n + model.friction * t);
  const Eigen::Vector3d nxt = n.cross(t);
  b1.v -= w1 * J;
  b2.v += w2 * J;
  if (w1 > 0.0)
    b1.w -= (2.5 / b1.radius) * w1 * jn * model.friction * nxt;
  if (w2 > 0.0)
    b2.w -= (2.5 / b2.radius) * w2 * jn * model.friction * nxt;
  return ContactOutcome::Sliding;
}

ContactOutcome collide_with_wall(const CollisionModel& model, const Eigen::Vector3d& n, Eigen::Vector3d& v,
                                 Eigen::Vector3d& w, double radius) {
  Eigen::Vector3d v_wall = Eigen::Vector3d::Zero();
  Eigen::Vector3d w_wall = Eigen::Vector3d::Zero();
  // The wall's "radius" multiplies its zero spin only.
  return collide(model, n, ContactBody{v, w, radius, 1.0}, ContactBody{v_wall, w_wall, 0.0, 0.0});
}

} // namespace lbmix::particles
