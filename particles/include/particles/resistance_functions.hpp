#pragma once
// Exact creeping-flow resistance of a sphere approaching a plane wall, or another sphere, along the
// line of centres: the reference the near-contact correction (near_contact.hpp) follows. Dimensionless
// throughout (lengths in the radius, forces in 6 pi mu a U); the same series are implemented
// independently in validation/reference/near_contact_resistance.py, which writes the reference CSVs.
//
// - brenner_wall_lambda: Brenner (1961, Chem. Eng. Sci. 16:242), sphere moving normal to a rigid
//   plane, lambda = F/(6 pi mu a U) with cosh(alpha) = h/a, h the centre-to-plane distance:
//     lambda = (4/3) sinh(alpha) sum_{n>=1} n(n+1)/((2n-1)(2n+3)) [ (2 sinh((2n+1)alpha)
//              + (2n+1) sinh(2 alpha)) / (4 sinh^2((n+1/2)alpha) - (2n+1)^2 sinh^2(alpha)) - 1 ].
// - brenner_free_surface_lambda: the same paper, normal to a plane free surface; two equal spheres
//   approaching each other at +-U have a shear-free symmetry plane midway, so this is their lambda
//   at h = a + s/2.
// - two_sphere_resistance: two spheres of radii a1, a2 moving along their line of centres with
//   V1, V2 (Stimson & Jeffery 1926, Proc. R. Soc. A 111:110, generalised to unequal spheres and
//   velocities: Maude 1961, Cooley & O'Neill 1969; Happel & Brenner, Low Reynolds Number
//   Hydrodynamics, sec. 6.3), in bispherical coordinates; per Gegenbauer order n a 4x4 system from
//   no slip on both spheres. Returns R with F_i = 6 pi mu sum_j R_ij V_j (drag, against the motion;
//   R_ij in the units of the radii).
// - squeeze_lambda: the resistance c to the relative normal velocity w of two spheres acted on by
//   equal and opposite forces (an internal force, as lubrication is), f = c w,
//   c = 6 pi mu / (G11 + G22 - 2 G12) with G = R^-1, normalised as lambda = c/(6 pi mu a*),
//   a* = a1 a2/(a1 + a2). For a wall (a2 = infinity) it is brenner_wall_lambda; for equal spheres
//   brenner_free_surface_lambda at h = a + s/2; far apart it tends to 1; near contact to
//   a*/s + K ln(a*/s) + O(1) with K = (1 + 7b + b^2)/(5 (1 + b)^2), b = a2/a1 (Jeffrey & Onishi
//   1984, JFM 139:261, X11A's g1 = 2b^2/(1+b)^3 and g2 = b(1 + 7b + b^2)/(5(1+b)^3) in this
//   normalisation: 1/5 for a wall, Cox & Brenner 1967; 9/20 for equal spheres, Jeffrey 1982).
// Accuracy: the series are summed until a term is below 1e-17 of the sum (about 22/alpha terms for
// the smaller bispherical coordinate alpha of the two surfaces), i.e. to round-off; near contact the
// 4x4 systems lose digits as 1/alpha^2: 1e-12 relative at s = 1e-3 a (checked against 40-digit
// arithmetic in the reference script). Cost ~ terms: 0.1 ms at s = 0.1 a, 5 ms at s = 2e-4 a.
#include <limits>

namespace lbmix::particles {

// lambda of a sphere moving normal to a rigid plane; h_over_a > 1. terms (optional): terms summed.
double brenner_wall_lambda(double h_over_a, int* terms = nullptr);
// lambda of a sphere moving normal to a plane free surface; h_over_a > 1.
double brenner_free_surface_lambda(double h_over_a, int* terms = nullptr);

struct TwoSphereResistance {
  double r11 = 0, r12 = 0, r21 = 0, r22 = 0; // F_i/(6 pi mu) = r_i1 V1 + r_i2 V2 (drag positive)
  int terms = 0;
};
// a1, a2 > 0, gap s > 0, a2/a1 in [1e-3, 1e3] (beyond, the terms needed grow as the ratio).
TwoSphereResistance two_sphere_resistance(double a1, double a2, double s);

inline constexpr double kWall = std::numeric_limits<double>::infinity();
// lambda = c/(6 pi mu a*) of the squeeze mode; a2 = kWall for a plane wall. s > 0.
double squeeze_lambda(double a1, double a2, double s);
// K of the logarithmic term of squeeze_lambda near contact, for b = a2/a1 (kWall: 1/5).
double squeeze_log_coefficient(double a1, double a2);

} // namespace lbmix::particles
