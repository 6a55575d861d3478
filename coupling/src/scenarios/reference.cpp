#include "coupling/scenarios/reference.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

namespace lbmix::coupling::reference {

namespace {

// Sangani & Acrivos (1982), Table 1, simple-cubic array: q_0..q_30 (validation.md §2; confirmed
// in waLBerla apps/benchmarks/FluidParticleCoupling/DragForceSphere.cpp).
constexpr std::array<double, 31> sa_q{
    1.000000,  1.418649,  2.012564,   2.331523,  2.564809, 2.584787, 2.873609, 3.340163,
    3.536763,  3.504092,  3.253622,   2.689757,  2.037769, 1.809341, 1.877347, 1.534685,
    0.9034708, 0.2857896, -0.5512626, -1.278724, 1.013350, 5.492491, 4.615388, -0.5736023,
    -2.865924, -4.709215, -6.870076,  0.1455304, 12.51891, 9.742811, -5.566269};

// ten Cate et al. (2002), Tables 1 and 2, via validation.md §1.
constexpr std::array<TenCateCase, 4> cases{{
    {"E1", 970.0, 0.373, 0.038, 1.5, 0.19, 0.947, 0.035986},
    {"E2", 965.0, 0.212, 0.060, 4.1, 0.53, 0.953, 0.05718},
    {"E3", 962.0, 0.113, 0.091, 11.6, 1.50, 0.959, 0.087269},
    {"E4", 960.0, 0.058, 0.128, 31.9, 4.13, 0.955, 0.12224},
}};

} // namespace

std::span<const double> sangani_acrivos_sc_coefficients() {
  return sa_q;
}

double sangani_acrivos_sc_drag(double chi) {
  if (!(chi >= 0.0 && chi <= 1.0))
    throw std::domain_error(fmt::format("Sangani-Acrivos SC drag: chi = {} outside [0, 1]", chi));
  // Horner's rule, highest power first.
  double k = 0.0;
  for (auto it = sa_q.rbegin(); it != sa_q.rend(); ++it)
    k = k * chi + *it;
  return k;
}

double hasimoto_sc_drag(double c) {
  if (!(c >= 0.0 && c <= std::numbers::pi / 6.0))
    throw std::domain_error(fmt::format("Hasimoto SC drag: c = {} outside [0, pi/6]", c));
  return 1.0 / (1.0 - 1.7601 * std::cbrt(c) + c - 1.5593 * c * c);
}

double sc_chi(double radius, double period) {
  return 2.0 * radius / period;
}

double sc_volume_fraction(double radius, double period) {
  return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius / (period * period * period);
}

std::span<const TenCateCase> ten_cate_cases() {
  return cases;
}

const TenCateCase& ten_cate_case(std::string_view name) {
  for (const auto& c : cases)
    if (c.name == name)
      return c;
  throw std::invalid_argument(fmt::format("unknown ten Cate case '{}' (expected E1, E2, E3 or E4)", name));
}

} // namespace lbmix::coupling::reference
