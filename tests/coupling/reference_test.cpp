#include "coupling/scenarios/reference.hpp"

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <numbers>
#include <sstream>

namespace lbmix::coupling::reference {
namespace {

// Rows of a '#'-commented CSV with a header line, as column name -> text.
std::vector<std::map<std::string, std::string>> read_csv(const std::string& name) {
  std::ifstream is(std::string(LBMIX_SOURCE_DIR) + "/validation/reference/" + name);
  EXPECT_TRUE(is.good()) << name;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::stringstream ss(l);
    std::string cell;
    while (std::getline(ss, cell, ','))
      out.push_back(cell);
    if (!l.empty() && l.back() == ',')
      out.emplace_back();
    return out;
  };
  while (std::getline(is, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    if (header.empty()) {
      header = split(line);
      continue;
    }
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i)
      row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

// Digits given in a decimal string: the table's own rounding, half a unit of its last digit.
double half_last_digit(const std::string& s) {
  const auto dot = s.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(s.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

TEST(SanganiAcrivos, TableValues) {
  // validation.md §2: K(0.5) = 2.8420 and the rest of its table, to the digits given there.
  EXPECT_NEAR(sangani_acrivos_sc_drag(0.5), 2.8420, 0.5e-4);
  EXPECT_DOUBLE_EQ(sangani_acrivos_sc_drag(0.0), 1.0); // isolated sphere: Stokes drag
  const auto rows = read_csv("sangani_acrivos_1982_sc.csv");
  ASSERT_EQ(rows.size(), 10u);
  for (const auto& r : rows) {
    const double chi = std::stod(r.at("chi"));
    const std::string& k = r.at("K_sangani");
    EXPECT_NEAR(sangani_acrivos_sc_drag(chi), std::stod(k), half_last_digit(k)) << "chi = " << chi;
    const double c = sc_volume_fraction(chi / 2.0, 1.0);
    EXPECT_NEAR(c, std::stod(r.at("c")), half_last_digit(r.at("c")) + 1e-12) << "chi = " << chi;
    if (const std::string& h = r.at("K_hasimoto"); !h.empty()) {
      EXPECT_NEAR(hasimoto_sc_drag(c), std::stod(h), half_last_digit(h)) << "chi = " << chi;
    }
  }
  EXPECT_EQ(sangani_acrivos_sc_coefficients().size(), 31u);
  EXPECT_THROW((void)sangani_acrivos_sc_drag(1.01), std::domain_error);
  EXPECT_THROW((void)sangani_acrivos_sc_drag(-0.1), std::domain_error);
}

TEST(SanganiAcrivos, FirstCoefficientIsHasimotosLeadingTerm) {
  // q1 = 1.7601 (pi/6)^(1/3) (validation.md §2): 1.418649 vs 1.41865 (1.7601 has 5 digits: 3e-5 relative).
  EXPECT_NEAR(sangani_acrivos_sc_coefficients()[1], 1.7601 * std::cbrt(std::numbers::pi / 6.0),
              1.418649 * 3e-5);
  // For dilute arrays the two agree (Hasimoto within 1 % for c <~ 0.05).
  for (double chi : {0.05, 0.1, 0.2, 0.3, 0.4}) {
    const double ks = sangani_acrivos_sc_drag(chi), kh = hasimoto_sc_drag(sc_volume_fraction(chi / 2, 1.0));
    EXPECT_NEAR(kh / ks, 1.0, 0.01) << chi;
  }
  EXPECT_DOUBLE_EQ(sc_chi(6.0, 24.0), 0.5);
}

TEST(TenCate, CasesMatchTheCsvAndTheirOwnDefinitions) {
  const auto rows = read_csv("ten_cate_2002_cases.csv");
  ASSERT_EQ(rows.size(), 4u);
  ASSERT_EQ(ten_cate_cases().size(), 4u);
  for (const auto& r : rows) {
    const auto& c = ten_cate_case(r.at("case"));
    EXPECT_EQ(c.fluid_density, std::stod(r.at("rho_f_kg_m3")));
    EXPECT_EQ(c.fluid_viscosity, std::stod(r.at("mu_f_Pa_s")));
    EXPECT_EQ(c.u_terminal, std::stod(r.at("u_inf_m_s")));
    EXPECT_EQ(c.reynolds, std::stod(r.at("Re")));
    EXPECT_EQ(c.stokes, std::stod(r.at("St")));
    EXPECT_EQ(c.u_max, std::stod(r.at("u_max_m_s")));
    EXPECT_EQ(c.u_max_over_u_terminal, std::stod(r.at("u_max_over_u_inf")));
    // Table 2 ratio: u_max/u_inf to the 3 decimals given.
    EXPECT_NEAR(c.u_max / c.u_terminal, c.u_max_over_u_terminal, 0.5e-3) << c.name;
    // Re = rho u d/mu, with u_inf rounded to 3 decimals (relative 0.0005/u_inf) and Re to 1 decimal.
    const double re = c.fluid_density * c.u_terminal * ten_cate_sphere_diameter / c.fluid_viscosity;
    EXPECT_NEAR(re, c.reynolds, c.reynolds * 0.0005 / c.u_terminal + 0.05) << c.name;
    // St = (rho_p/rho_f) Re/9 (Basilisk's definition): St given to 2 decimals, Re to 1 decimal.
    const double st_factor = ten_cate_sphere_density / c.fluid_density / 9.0;
    EXPECT_NEAR(st_factor * c.reynolds, c.stokes, 0.005 + st_factor * 0.05) << c.name;
  }
  EXPECT_THROW((void)ten_cate_case("E5"), std::invalid_argument);
  EXPECT_EQ(ten_cate_container[2], 0.160);
}

TEST(TenCate, DigitisedPointsAreConsistent) {
  const auto rows = read_csv("ten_cate_2002_points.csv");
  ASSERT_FALSE(rows.empty());
  for (const auto& r : rows) {
    const auto& c = ten_cate_case(r.at("case")); // every case name is known
    if (const auto& u = r.at("u_m_s"); !u.empty()) {
      // Digitised speeds lie between 0 and the digitised plateau, at most 7 % above Table 2's u_max
      // (validation.md: the E1/E2 plateaus sit about 4 % above it).
      EXPECT_GT(std::stod(u), 0.0);
      EXPECT_LT(std::stod(u), 1.07 * c.u_max) << r.at("t_s");
    }
  }
  EXPECT_EQ(read_csv("ten_cate_2002_phases.csv").size(), 3u);
}

} // namespace
} // namespace lbmix::coupling::reference
