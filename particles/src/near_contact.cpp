#include "particles/near_contact.hpp"

#include "particles/lubrication.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace lbmix::particles {

namespace {
// Table grid: ln(s/a*) from ln(1e-4) in steps of 0.05 (Catmull-Rom error ~ h^4 f'''' ~ 1e-7 of f).
// Below 1e-4 f is held at its value there: the next term of the near-contact expansion, O(xi ln xi),
// changes f by < 1e-3 xi_0 ~ 1e-7 (against lambda ~ 1e4).
constexpr double kTableXi0 = 1e-4;
constexpr double kTableStep = 0.05;
// Range of the exact model's correction, 10 delta + 40 eps: beyond, the leak's share
// lambda(s) - lambda(sqrt(s^2 + delta^2)) ~ delta^2/(2 s^2) lambda and the excess thickness's
// ~ eps |dln lambda/ds| lambda (~ eps/(3a) at s ~ a) are below ~0.5 % of lambda.
constexpr double kRangeOverDelta = 10.0;
constexpr double kRangeOverEps = 40.0;
} // namespace

SqueezeTable::SqueezeTable(double a1, double a2, double max_gap_over_astar) : a1_(a1), a2_(a2) {
  if (!(a1 > 0.0) || !(a2 > 0.0))
    throw std::invalid_argument("SqueezeTable: radii must be > 0");
  astar_ = std::isinf(a2) ? a1 : a1 * a2 / (a1 + a2);
  K_ = squeeze_log_coefficient(a1, a2);
  x0_ = std::log(kTableXi0);
  h_ = kTableStep;
  const double x1 = std::log(std::max(max_gap_over_astar, 2 * kTableXi0));
  const int n = int(std::ceil((x1 - x0_) / h_)) + 3; // one point beyond each end for the cubic
  f_.resize(std::size_t(n));
  for (int k = 0; k < n; ++k) {
    const double xi = std::exp(x0_ + (k - 1) * h_);
    f_[std::size_t(k)] = squeeze_lambda(a1, a2, xi * astar_) - 1.0 / xi - K_ * std::log(1.0 / xi);
  }
  x0_ -= h_; // f_[0] sits one step below ln(1e-2)
}

double SqueezeTable::lambda(double s) const {
  const double xi = s / astar_;
  const double x = std::log(xi);
  double f;
  const double u = (x - x0_) / h_;
  if (u <= 1.0) {
    f = f_[1]; // below xi = 1e-2: the near-contact form with the constant matched there
  } else {
    const int k = int(u);
    if (k + 2 >= int(f_.size()))
      throw std::out_of_range("SqueezeTable::lambda: gap beyond the table");
    const double t = u - k;
    const double p0 = f_[std::size_t(k - 1)], p1 = f_[std::size_t(k)], p2 = f_[std::size_t(k + 1)],
                 p3 = f_[std::size_t(k + 2)];
    // Catmull-Rom spline through p1 (t = 0) and p2 (t = 1).
    f = p1 + 0.5 * t * (p2 - p0 + t * (2 * p0 - 5 * p1 + 4 * p2 - p3 + t * (3 * (p1 - p2) + p3 - p0)));
  }
  return 1.0 / xi + K_ * std::log(1.0 / xi) + f;
}

NearContactResistance::NearContactResistance(const NearContactParams& p) : p_(p) {
  if (!(p.viscosity >= 0.0))
    throw std::invalid_argument("NearContactParams: viscosity must be >= 0");
  if (!(p.s1_over_a > 0.0))
    throw std::invalid_argument("NearContactParams: need s1_over_a > 0");
  if (p.model == LubricationModel::Paper && !(p.s0_over_a > p.s1_over_a))
    throw std::invalid_argument("NearContactParams: need s1_over_a < s0_over_a");
  if (!(p.reference_radius >= 0.0))
    throw std::invalid_argument("NearContactParams: reference_radius must be >= 0");
  if (p.model == LubricationModel::Exact && (!(p.grid_spacing > 0.0) || !(p.diffusion_length >= 0.0)))
    throw std::invalid_argument("NearContactParams: need grid_spacing > 0 and diffusion_length >= 0");
}

double NearContactResistance::delta(double a_i, double a_j) const {
  if (std::isinf(a_i))
    std::swap(a_i, a_j);
  // The harmonic mean radius 2 a_i a_j/(a_i + a_j) of a pair (a for equal spheres); a for a wall.
  const double abar = std::isinf(a_j) ? a_i : 2.0 * a_i * a_j / (a_i + a_j);
  const double l = p_.diffusion_length / p_.grid_spacing;
  return std::max(0.0, p_.delta0 + p_.delta1 * l) * std::sqrt(abar * p_.grid_spacing);
}

double NearContactResistance::eps(double a_i, double a_j) const {
  const bool wall = std::isinf(a_i) || std::isinf(a_j);
  const double l = p_.diffusion_length / p_.grid_spacing;
  const double e = wall ? p_.eps_wall0 + p_.eps_wall1 * l : p_.eps_pair0 + p_.eps_pair1 * l;
  // The same geometric scale as delta (the a = 8, nu = 0.003 pair: eps grows like sqrt(a)).
  const double abar = wall ? (std::isinf(a_i) ? a_j : a_i) : 2.0 * a_i * a_j / (a_i + a_j);
  return std::max(0.0, e) * std::sqrt(abar * p_.grid_spacing);
}

double NearContactResistance::a0(double a_i, double a_j) const {
  return p_.reference_radius > 0.0 ? p_.reference_radius : std::min(a_i, a_j);
}

double NearContactResistance::range(double a_i, double a_j) const {
  return p_.model == LubricationModel::Paper
             ? p_.s0_over_a * a0(a_i, a_j)
             : kRangeOverDelta * delta(a_i, a_j) + kRangeOverEps * eps(a_i, a_j);
}

double NearContactResistance::max_range(double a_max) const {
  return p_.model == LubricationModel::Paper
             ? p_.s0_over_a * (p_.reference_radius > 0.0 ? p_.reference_radius : a_max)
             : std::max(range(a_max, a_max), range(a_max, kWall));
}

const SqueezeTable& NearContactResistance::table(double a_i, double a_j) {
  const auto key = std::make_pair(std::min(a_i, a_j), std::max(a_i, a_j));
  auto it = tables_.find(key);
  if (it == tables_.end()) {
    const double astar =
        std::isinf(key.second) ? key.first : key.first * key.second / (key.first + key.second);
    const double r = range(key.first, key.second), d = delta(key.first, key.second);
    const double max_gap = std::sqrt(r * r + d * d);
    it = tables_.emplace(key, SqueezeTable(key.first, key.second, 1.05 * max_gap / astar)).first;
  }
  return it->second;
}

double NearContactResistance::coefficient(double a_i, double a_j, double s) {
  if (std::isinf(a_i))
    std::swap(a_i, a_j); // the wall (if any) is a_j
  const double ref = a0(a_i, a_j);
  const double s1 = p_.s1_over_a * ref;
  if (p_.model == LubricationModel::Paper) {
    const double s0 = p_.s0_over_a * ref;
    if (s > s0)
      return 0.0;
    // The scalar of Eq. 4 at unit n·Δu (the wall as the a_i -> infinity limit: first argument).
    return lubrication_magnitude(p_.viscosity, a_j, a_i, s, 1.0, s0, s1);
  }
  const double d = delta(a_i, a_j), e = eps(a_i, a_j);
  if (s >= range(a_i, a_j) || (d == 0.0 && e == 0.0))
    return 0.0;
  const auto& t = table(a_i, a_j);
  const double st = std::max(s, s1);
  const double open = std::max(st - e, 0.0);
  const double resolved = t.lambda(std::sqrt(open * open + d * d));
  return 6.0 * std::numbers::pi * p_.viscosity * t.reduced_radius() * (t.lambda(st) - resolved);
}

} // namespace lbmix::particles
