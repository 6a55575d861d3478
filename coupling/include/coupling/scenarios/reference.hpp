#pragma once
// Validation references of the coupled method (design.md ladder, steps 2 and 4), with their
// sources. Numbers are copied from ../shared/reference/validation.md, which names where each was
// confirmed; the digitised time histories are in validation/reference/ten_cate_2002_*.csv.
// Drag laws of a single sphere (Abraham, Schiller–Naumann) and the hard-sphere collision closed
// forms live in particles/, not here.
#include <array>
#include <span>
#include <string_view>

namespace lbmix::coupling::reference {

// ---- Stokes drag of a simple-cubic array -------------------------------------------------------
// K = F/(6πμaU), U the superficial (volume-averaged) velocity; χ = (c/c_max)^(1/3) with
// c_max = π/6, which for a simple-cubic array of spheres of radius a and period L is χ = 2a/L.

// Sangani & Acrivos (1982), Int. J. Multiphase Flow 8:343, Eq. 60 with the coefficients of their
// Table 1 for the simple-cubic array: K = Σ_{s=0}^{30} q_s χ^s (as used by waLBerla's
// DragForceSphere tests). Valid up to close packing χ = 1. Throws std::domain_error outside [0, 1].
double sangani_acrivos_sc_drag(double chi);
// The 31 coefficients q_0..q_30.
std::span<const double> sangani_acrivos_sc_coefficients();
// Hasimoto (1959), leading terms for the simple-cubic array, as a function of the volume fraction
// c: K ≈ 1/(1 − 1.7601 c^(1/3) + c − 1.5593 c²). Within ~1 % of Sangani–Acrivos only for
// c ≲ 0.05 (χ ≲ 0.45); diverges near c ≈ 0.27. Throws std::domain_error for c outside [0, π/6].
double hasimoto_sc_drag(double c);
// χ = 2a/L and c = (4/3)πa³/L³ of a simple-cubic array.
double sc_chi(double radius, double period);
double sc_volume_fraction(double radius, double period);

// ---- ten Cate, Nieuwstad, Derksen & Van den Akker (2002), Phys. Fluids 14:4012 ----------------
// A nylon sphere settling in silicon oil in a closed box; cases E1–E4 (Tables 1 and 2; values
// as copied by waLBerla's SettlingSphere tests and LBDEMcoupling; see validation.md §1).
struct TenCateCase {
  std::string_view name;        // "E1".."E4"
  double fluid_density;         // ρf [kg/m³]
  double fluid_viscosity;       // μf [Pa s]
  double u_terminal;            // u∞ [m/s] (Table 1; from the Abraham drag law)
  double reynolds;              // Re = ρf u∞ d/μf (Table 1)
  double stokes;                // St = (ρp/ρf) Re/9 (Table 1)
  double u_max_over_u_terminal; // experiment's u_max/u∞ (Table 2)
  double u_max;                 // experiment's largest settling speed [m/s] (Table 2)
};
inline constexpr double ten_cate_sphere_diameter = 0.015;                       // d [m]
inline constexpr double ten_cate_sphere_density = 1120.0;                       // ρp [kg/m³] (nylon)
inline constexpr std::array<double, 3> ten_cate_container{0.100, 0.100, 0.160}; // W × D × H [m], g along H
inline constexpr double ten_cate_initial_gap = 0.120; // floor to sphere bottom at release [m]
inline constexpr double ten_cate_gravity =
    9.81; // g [m/s²]; standard value, not from validation.md (unconfirmed)

std::span<const TenCateCase> ten_cate_cases();
// The case named `name` ("E1".."E4", case-sensitive); throws std::invalid_argument otherwise.
const TenCateCase& ten_cate_case(std::string_view name);

} // namespace lbmix::coupling::reference
