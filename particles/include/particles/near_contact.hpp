#pragma once
// The normal near-contact (lubrication) resistance c(s) of a sphere pair or a sphere and a wall: the
// force F_i = c (n·Δu) n on sphere i (-F_i on j) that is added to the resolved hydrodynamic force,
// n from i to j, Δu = u_j - u_i, s the surface gap (hydrodynamic radii). Two models:
//
// Paper (the paper's Eq. 4, "paper"): c = 6 pi mu a*^2 (1/max(s, s1) - 1/s0) for s <= s0, 0 beyond,
//   a* = a_i a_j/(a_i + a_j) (a_i for a wall: the limit a_j -> infinity), s0 = s0_over_a a0,
//   s1 = s1_over_a a0 with a0 = reference_radius, or the smaller radius of the pair if that is 0
//   (paper: s0 = 0.2 a0, s1 = 2e-4 a0; lubrication.hpp has the explicit form).
// Exact (the default, "exact"): the exact creeping-flow squeeze resistance (resistance_functions.hpp;
//   Brenner 1961 for walls, the bispherical two-sphere solution for pairs) minus the part the grid
//   already resolves:
//     c = 6 pi mu a* [lambda(s~) - lambda(s_eff(s~))],   s_eff = sqrt(max(s - eps, 0)^2 + delta^2),
//   s~ = max(s, s1), for s below the range 10 delta + 40 eps (where the correction has fallen below
//   ~0.5 % of lambda), 0 beyond. The immersed boundary resolves the flow of a gap s as if it were the
//   gap s_eff: two effects of its diffuse surfaces (kernel width ~3 dx, markers inside the
//   hydrodynamic radius by the calibrated offset a - a_g):
//   - delta, the leak: with one or two nodes across, the gap flow passes through the diffuse
//     surfaces, so the resolved force saturates at lambda(delta) instead of diverging;
//   - eps, the excess thickness: in a gap a few spacings wide the forced layer reaches further than
//     the far-field hydrodynamic radius says, the gap is narrower than its nominal width and the
//     resolved force exceeds the exact one (two diffuse layers, sphere pairs, at low viscosity: up to
//     +50 % at s = 0.05 a for a = 6, nu = 0.003).
//   Both depend on the viscosity, through the distance momentum diffuses in one step,
//   l = sqrt(nu dt) (measured at tau = 1, 0.6, 0.55, 0.509; validation/near_contact/README.md), and
//   both grow with the radius like sqrt(a dx) (delta 0.74 dx at a = 6, 0.85 dx at a = 8, tau = 1):
//     delta = sqrt(abar dx) (delta0 + delta1 l/dx),   eps = sqrt(abar dx) (eps0 + eps1 l/dx),
//   abar = a (wall) or the harmonic mean radius 2 a_i a_j/(a_i + a_j) (pair), eps0, eps1 separate
//   for sphere-wall (one diffuse surface) and sphere-sphere (two) contacts. The correction is
//   negative where eps dominates (the grid over-resists); the implicit update keeps it stable
//   (implicit_lubrication.hpp). With the correction the total, resolved + lubrication, is
//   lambda(s~): the exact solution down to the saturation gap s1.
//   It generalises the lambda(s) - lambda(s_c) form of Nguyen & Ladd (2002, PRE 66:046708) and later
//   resolved-particle codes, whose fixed activation gap s_c leaves the force short just above s_c
//   (the resolved part is already deficient there) and too large below it (the resolved part still
//   grows). lambda is evaluated from per-pair tables (SqueezeTable) built from the exact series.
#include "particles/resistance_functions.hpp"

#include <cstddef>
#include <map>
#include <utility>
#include <vector>

namespace lbmix::particles {

enum class LubricationModel { Paper, Exact };

struct NearContactParams {
  LubricationModel model = LubricationModel::Exact;
  double viscosity = 0.0; // dynamic viscosity mu (>= 0)
  // Saturation (both models) and the paper's switch-on gap, over a0 (a0: reference_radius, or the
  // smaller radius of the pair when 0; the sphere's radius against a wall).
  double s0_over_a = 0.2;
  double s1_over_a = 2e-4;
  double reference_radius = 0.0;
  // Exact model (see above; lengths absolute: grid_spacing dx, diffusion_length l = sqrt(nu dt)).
  double grid_spacing = 1.0;
  double diffusion_length = 0.0;
  // Fitted at a = 6 (tau = 1, 0.6, 0.509) and a = 8 (tau = 1), checked at a = 6, tau = 0.55 and a = 8,
  // nu = 0.003 (validation/near_contact/fit.txt):
  double delta0 = 0.0374, delta1 = 0.690;        // delta = sqrt(abar dx) (delta0 + delta1 l/dx)
  double eps_wall0 = 0.0196, eps_wall1 = 0.0045; // sphere-wall eps = sqrt(abar dx) (eps_wall0 + ...)
  double eps_pair0 = 0.123, eps_pair1 = -0.257;  // sphere-sphere eps
  bool walls = true;                             // include the box walls
};

// lambda(s) = c/(6 pi mu a*) of the exact squeeze mode of one pair of radii (a2 = kWall for a
// wall), for s/a* up to a maximum, from a table on a uniform grid in x = ln(s/a*) of the smooth
// remainder f = lambda - a*/s - K ln(a*/s) (K: squeeze_log_coefficient), cubic (Catmull-Rom)
// interpolation. Below s/a* = 1e-4 the near-contact form a*/s + K ln(a*/s) + f(1e-4) is used (its
// next term, O(xi ln xi), is < 1e-7 there). Accuracy: 1e-6 relative (tested); a table costs ~10 ms.
class SqueezeTable {
public:
  SqueezeTable(double a1, double a2, double max_gap_over_astar);
  double lambda(double s) const; // s > 0 (a gap, absolute length)
  double reduced_radius() const { return astar_; }

private:
  double a1_, a2_, astar_, K_;
  double x0_, h_; // grid start and spacing in ln(s/a*)
  std::vector<double> f_;
};

// c(s) of the configured model for a pair of radii (a_j = kWall for a wall). Keeps the tables it
// builds (one per pair of radii, keyed by the radii; ~2 ms each): not thread-safe.
class NearContactResistance {
public:
  explicit NearContactResistance(const NearContactParams& p);
  // c >= 0 for gap s; 0 beyond the model's range (s0 or 10 delta). s may be <= 0 (saturated).
  double coefficient(double a_i, double a_j, double s);
  // The exact model's leak delta and excess thickness eps for these radii (a_j = kWall: a wall).
  double delta(double a_i, double a_j) const;
  double eps(double a_i, double a_j) const;
  // The largest gap with c > 0 for these radii.
  double range(double a_i, double a_j) const;
  // The largest range over any pair with radii up to a_max (for the neighbour search).
  double max_range(double a_max) const;
  const NearContactParams& params() const { return p_; }

private:
  double a0(double a_i, double a_j) const;
  const SqueezeTable& table(double a_i, double a_j);
  NearContactParams p_;
  std::map<std::pair<double, double>, SqueezeTable> tables_;
};

} // namespace lbmix::particles
