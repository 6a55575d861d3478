#include "particles/implicit_lubrication.hpp"

#include "particles/velocity_update.hpp"

#include <omp.h>
#include <stdexcept>

namespace lbmix::particles {

namespace {
// A negative coefficient (the exact model where the grid over-resists) must not amplify the relative
// velocity by more than 1/(1 - kMaxAntiDamping) per step; it is ~1e-3 in practice (c < 0 only at low
// viscosity, where c dt/m is small), the bound only guards unusual parameters.
constexpr double kMaxAntiDamping = 0.5;
double limited(double c, double dt_inv_mass) {
  return (c < 0.0 && c * dt_inv_mass < -kMaxAntiDamping) ? -kMaxAntiDamping / dt_inv_mass : c;
}
} // namespace

ImplicitLubrication::ImplicitLubrication(const NearContactParams& p, bool pairs)
    : resistance_(p), pairs_(pairs) {}

void ImplicitLubrication::apply(SphereSet& s, const Box& box, double dt, std::span<Eigen::Vector3d> force) {
  const std::size_t n = s.size();
  if (force.size() != n)
    throw std::invalid_argument("ImplicitLubrication::apply: force needs one entry per sphere");
  stats_ = {};
  if (n == 0)
    return;
  // Masses as the velocity update computes them (velocity_update.hpp), so that a sphere alone at a
  // wall gets the same bits as the update it replaced in the coupling.
  auto mass = [&](std::size_t i) { return s.density[i] * sphere_volume(s.radius[i]); };

  // Walls: partner immobile and at rest. n points from the sphere to the wall, so w = n·(0 - u) and
  // the new normal component is set directly, u_n' = u_n/(1 + c dt/m).
  if (resistance_.params().walls) {
    for (std::size_t i = 0; i < n; ++i) {
      const double a = s.radius[i];
      for (int ax = 0; ax < 3; ++ax) {
        if (box.periodic[ax])
          continue;
        for (int side = 0; side < 2; ++side) {
          const double gap =
              side == 0 ? s.position[i][ax] - a - box.lo[ax] : box.hi[ax] - s.position[i][ax] - a;
          if (gap > resistance_.range(a, kWall))
            continue;
          const double c = resistance_.coefficient(a, kWall, gap);
          if (c == 0.0)
            continue;
          ++stats_.wall_contacts;
          const double sign = side == 0 ? -1.0 : 1.0; // sign * u[ax]: the speed toward this wall
          Eigen::Vector3d& u = s.velocity[i];
          const double un = sign * u[ax];
          double un_new = un;
          double cl = c;
          if (s.mobile[i]) {
            const double m = mass(i);
            cl = limited(c, dt / m);
            stats_.max_explicit_number = std::max(stats_.max_explicit_number, cl * dt / m);
            un_new = un / (1.0 + cl * dt / m);
            u[ax] = sign * un_new;
          }
          // F = c w' n with w' = -un_new and n = sign e_ax: the force pushes the sphere off the wall.
          force[i][ax] -= sign * cl * un_new;
        }
      }
    }
  }
  if (!pairs_ || n < 2)
    return;
  ns_.build(s.position, s.radius, box, resistance_.max_range(s.max_radius()));
  const auto pairs = ns_.pairs();
  // The pairs' coefficients first, in parallel: they depend on the positions only, which the sweep
  // does not change (the velocities it does change come after); each thread with its own copy of
  // the resistance, whose table cache grows as it meets radii (the same tables on every copy). The
  // base tank's 59 000 pairs within range took 7-9 ms a step on one thread.
  const int threads = omp_get_max_threads();
  const bool parallel = pairs.size() >= 4096 && threads > 1;
  if (parallel && thread_resistance_.size() + 1 < std::size_t(threads))
    thread_resistance_.resize(std::size_t(threads) - 1, resistance_);
  pair_coefficient_.resize(pairs.size());
  // The arm from i to j (both passes compute it alike: the same bits).
  auto arm = [&](const NeighbourPair& pr) -> Eigen::Vector3d {
    return s.position[pr.j] + NeighbourSearch::shift(pr, box) - s.position[pr.i];
  };
#pragma omp parallel if (parallel)
  {
    const int t = omp_get_thread_num();
    NearContactResistance& res = t == 0 ? resistance_ : thread_resistance_[std::size_t(t) - 1];
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto& pr = pairs[k];
      const double d = arm(pr).norm(), gap = d - (s.radius[pr.i] + s.radius[pr.j]);
      double c = 0.0;
      if (d > 0.0 && !(gap > res.range(s.radius[pr.i], s.radius[pr.j])))
        c = res.coefficient(s.radius[pr.i], s.radius[pr.j], gap);
      pair_coefficient_[k] = c;
    }
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const double c = pair_coefficient_[k];
    if (c == 0.0)
      continue;
    const auto& pr = pairs[k];
    const std::size_t i = pr.i, j = pr.j;
    const Eigen::Vector3d r = arm(pr);
    const double d = r.norm();
    ++stats_.pair_contacts;
    const Eigen::Vector3d nrm = r / d;
    const double inv_i = s.mobile[i] ? 1.0 / mass(i) : 0.0, inv_j = s.mobile[j] ? 1.0 / mass(j) : 0.0;
    const double cl = limited(c, dt * (inv_i + inv_j));
    const double x = cl * dt * (inv_i + inv_j);
    stats_.max_explicit_number = std::max(stats_.max_explicit_number, x);
    const double w = nrm.dot(s.velocity[j] - s.velocity[i]);
    const double w_new = w / (1.0 + x);
    const double impulse = cl * dt * w_new; // along n on i, against n on j
    s.velocity[i] += (impulse * inv_i) * nrm;
    s.velocity[j] -= (impulse * inv_j) * nrm;
    force[i] += (cl * w_new) * nrm;
    force[j] -= (cl * w_new) * nrm;
  }
}

} // namespace lbmix::particles
