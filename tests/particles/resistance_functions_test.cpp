// The exact two-body resistance series against their known limits, against each other, and
// against the reference CSVs that the independent Python implementation wrote
// (validation/reference/near_contact_resistance.py).
#include "particles/resistance_functions.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lp = lbmix::particles;

TEST(ResistanceFunctions, BrennerWallLimits) {
  // Far from the wall: Lorentz's reflection lambda = 1 + (9/8)(a/h) + O((a/h)^3); at h = 100 a
  // the O(1e-6) remainder (and the (9/8)^2 (a/h)^2 = 1.3e-4 of the summed reflections) bound the
  // difference from the first reflection by 2e-4.
  EXPECT_NEAR(lp::brenner_wall_lambda(100.0), 1.0 + 9.0 / 800.0, 2e-4);
  // Near contact: 1/xi + (1/5) ln(1/xi) + C_w + O(xi ln xi) (Cox & Brenner 1967). The O(1) constant
  // converges: the remainder changes by less than 5e-3 between xi = 1e-3 and 1e-4 (the xi ln xi
  // term is ~ 7e-3 xi ln(1/xi) ~ 5e-5 there; 5e-3 only guards the constant's existence).
  auto rem = [](double xi) {
    return lp::brenner_wall_lambda(1.0 + xi) - 1.0 / xi - 0.2 * std::log(1.0 / xi);
  };
  EXPECT_NEAR(rem(1e-3), rem(1e-4), 5e-3);
  // The constant is 0.9713 as quoted by resolved-particle codes (e.g. Costa et al. 2015, PRE 92:053012).
  EXPECT_NEAR(rem(1e-4), 0.9713, 2e-3);
}

TEST(ResistanceFunctions, TwoSphereSeriesReproducesBrennerAndStimsonJeffery) {
  // Equal spheres approaching each other at +-1: the squeeze lambda is Brenner's free-surface
  // lambda at h = a + s/2 (mirror symmetry). Two independent series: they agree to round-off
  // (1e-10 relative allows the digits the 4x4 systems lose near contact, ~1/alpha^2).
  for (double s : {2.0, 1.0, 0.3, 0.1, 0.01, 1e-3}) {
    const double fs = lp::brenner_free_surface_lambda(1.0 + 0.5 * s);
    EXPECT_NEAR(lp::squeeze_lambda(1.0, 1.0, s), fs, 1e-10 * fs) << "s = " << s;
    // and in lengths: the force on each sphere at speed U is 6 pi mu a U (R11 - R12)
    const auto r = lp::two_sphere_resistance(2.0, 2.0, 2.0 * s);
    EXPECT_NEAR((r.r11 - r.r12) / 2.0, fs, 1e-10 * fs);
    EXPECT_NEAR(r.r12, r.r21, 1e-10 * std::abs(r.r12)); // reciprocity
  }
  // Two equal spheres translating together along their line of centres (Stimson & Jeffery 1926):
  // lambda = R11 + R12 falls from 1 (far apart) to 0.645 at contact; at s = 1e-4 a it is 0.6451
  // (their value 0.645 to the three digits they give).
  const auto touching = lp::two_sphere_resistance(1.0, 1.0, 1e-4);
  EXPECT_NEAR(touching.r11 + touching.r12, 0.645, 1e-3);
  const auto far = lp::two_sphere_resistance(1.0, 1.0, 200.0);
  EXPECT_NEAR(far.r11 + far.r12, 1.0 - 1.5 / 202.0, 1e-4); // one Oseen reflection, 3a/(2d)
  // A large second sphere is a wall to the small one: R11 -> Brenner's lambda with a correction
  // O(a1/a2) (the reference script finds -1.19 a1/a2 at s = 0.5 a1 for a2/a1 = 1e2 ... 1e5).
  const auto big = lp::two_sphere_resistance(1.0, 1000.0, 0.5);
  EXPECT_NEAR(big.r11, lp::brenner_wall_lambda(1.5), 2e-3 * big.r11);
}

TEST(ResistanceFunctions, SqueezeLambdaLimitsForUnequalSpheres) {
  for (double b : {7.0 / 6.0, 2.0, 4.0}) {
    // Far apart: the two Stokes drags in series, lambda -> 1 (first correction O(a/d)).
    EXPECT_NEAR(lp::squeeze_lambda(1.0, b, 300.0), 1.0, 0.02) << "b = " << b;
    // Near contact: a*/s + K ln(a*/s) + O(1), the O(1) remainder converging (changes < 1e-2
    // between s = 1e-3 and 1e-4 while the leading term grows from ~1e3 to ~1e4).
    const double astar = b / (1 + b), K = lp::squeeze_log_coefficient(1.0, b);
    auto rem = [&](double s) { return lp::squeeze_lambda(1.0, b, s) - astar / s - K * std::log(astar / s); };
    EXPECT_NEAR(rem(1e-3), rem(1e-4), 1e-2) << "b = " << b;
    // Symmetric in the two spheres.
    EXPECT_NEAR(lp::squeeze_lambda(b, 1.0, 0.05 * b), lp::squeeze_lambda(1.0, b, 0.05 * b),
                1e-9 * lp::squeeze_lambda(1.0, b, 0.05 * b));
  }
  EXPECT_EQ(lp::squeeze_log_coefficient(1.0, lp::kWall), 0.2);
  EXPECT_DOUBLE_EQ(lp::squeeze_log_coefficient(1.0, 1.0), 9.0 / 20.0);
  EXPECT_EQ(lp::squeeze_lambda(3.0, lp::kWall, 0.3), lp::brenner_wall_lambda(1.1));
  EXPECT_THROW(lp::squeeze_lambda(1.0, 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(lp::brenner_wall_lambda(1.0), std::invalid_argument);
}

namespace {
// Rows of a reference CSV (comment lines start with '#'; the first other line is the header).
std::vector<std::vector<double>> read_csv(const std::string& path, std::vector<std::string>& header) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> cells;
    while (std::getline(ss, cell, ','))
      cells.push_back(cell);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::vector<double> row;
    for (const auto& c : cells) // empty cells (not applicable) as NaN
      row.push_back(c.empty() ? std::nan("") : std::stod(c));
    rows.push_back(row);
  }
  return rows;
}
} // namespace

TEST(ResistanceFunctions, MatchesReferenceCsv) {
  // The CSV was written by the Python implementation (numpy, a different basis); both sum to
  // round-off, so they agree to the digits the near-contact systems keep: 1e-9 relative.
  std::vector<std::string> header;
  const auto rows =
      read_csv(std::string(LBMIX_SOURCE_DIR) + "/validation/reference/near_contact_squeeze.csv", header);
  ASSERT_GT(rows.size(), 50u) << "missing or short reference file";
  ASSERT_EQ(header.at(0), "a2_over_a1");
  ASSERT_EQ(header.at(1), "s_over_a1");
  ASSERT_EQ(header.at(2), "lambda_squeeze");
  for (const auto& r : rows) {
    const double b = r[0], s = r[1];
    const double a2 = b == 0.0 ? lp::kWall : b; // 0 marks the wall rows
    EXPECT_NEAR(lp::squeeze_lambda(1.0, a2, s), r[2], 1e-9 * r[2]) << "b = " << b << ", s = " << s;
  }
}
