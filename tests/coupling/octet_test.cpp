// The internal-fluid momentum's eight lanes (coupling/src/step/octet.hpp) against one scalar model
// of them: the AVX-512 form on a machine that has it, the AVX2 form on one that has not, each
// compiled for the machine it runs on, both held to the same lane-by-lane values and the same order
// of the final sum. Equal bits here on both kinds of machine are what makes the internal momentum
// (and through it every run with spheres) the same on both builds; before this test, only a
// validation figure (ten Cate E4) compared them.
#include "octet.hpp"

// octet_avx2_test.cpp includes this file with its own suite name and the 256-bit form.
#ifndef LBMIX_OCTET_SUITE
#define LBMIX_OCTET_SUITE InternalLanes
#endif

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#if LBMIX_INTERNAL_LANES
namespace {

using lbmix::coupling::detail::add_internal_chunk;
using lbmix::coupling::detail::Oct;
using lbmix::coupling::detail::oct_vector_bits;

// The lanes as the vector forms define them, one double each: std::fma rounds once, as the fused
// instructions do; max and min as the instructions' (the second operand when the first is not
// greater, or smaller: a NaN gives it); masked lanes +0.
struct Model {
  double v[8];
  static Model all(double x) {
    Model m;
    for (double& e : m.v)
      e = x;
    return m;
  }
  static Model zero() { return all(0.0); }
  static Model index() {
    Model m;
    for (int j = 0; j < 8; ++j)
      m.v[j] = double(j);
    return m;
  }
  static Model load(unsigned k, const double* p) {
    Model m;
    for (int j = 0; j < 8; ++j)
      m.v[j] = (k >> j) & 1u ? p[j] : 0.0;
    return m;
  }
  friend Model operator+(const Model& a, const Model& b) {
    Model m;
    for (int j = 0; j < 8; ++j)
      m.v[j] = a.v[j] + b.v[j];
    return m;
  }
  friend Model operator*(const Model& a, const Model& b) {
    Model m;
    for (int j = 0; j < 8; ++j)
      m.v[j] = a.v[j] * b.v[j];
    return m;
  }
  static Model fmadd(const Model& a, const Model& b, const Model& c) {
    Model m;
    for (int j = 0; j < 8; ++j)
      m.v[j] = std::fma(a.v[j], b.v[j], c.v[j]);
    return m;
  }
  static Model fmsub(const Model& a, const Model& b, const Model& c) {
    Model m;
    for (int j = 0; j < 8; ++j)
      m.v[j] = std::fma(a.v[j], b.v[j], -c.v[j]);
    return m;
  }
  static Model phi(unsigned k, const Model& reach, const Model& r2) {
    Model m;
    for (int j = 0; j < 8; ++j) {
      if (!((k >> j) & 1u)) {
        m.v[j] = 0.0;
        continue;
      }
      const double d = reach.v[j] - std::sqrt(r2.v[j]);
      const double lo = d > 0.0 ? d : 0.0;
      m.v[j] = lo < 1.0 ? lo : 1.0;
    }
    return m;
  }
  // Lane j + lane j + 4, then those of 0 and 2 and of 1 and 3, then the pair.
  double sum() const { return ((v[0] + v[4]) + (v[2] + v[6])) + ((v[1] + v[5]) + (v[3] + v[7])); }
  // Another order (lanes one after the other): the test must tell it apart.
  double sequential_sum() const {
    double s = v[0];
    for (int j = 1; j < 8; ++j)
      s += v[j];
    return s;
  }
};

template <class L>
struct Sums {
  L P0 = L::zero(), P1 = L::zero(), P2 = L::zero(), L0 = L::zero(), L1 = L::zero(), L2 = L::zero();
};

// One run of `count` cells from offset rx0 along x, at (ry, rz) from the centre, in chunks of 8 as
// measure_internal_momentum takes them (the last one masked).
template <class L>
void add_run(Sums<L>& s, const double* ux, const double* uy, const double* uz, std::uint32_t count,
             double rx0, double ry, double rz, double reach) {
  const L lane = L::index(), vry = L::all(ry), vrz = L::all(rz), vryz2 = L::all(ry * ry + rz * rz),
          vreach = L::all(reach);
  for (std::uint32_t q = 0; q < count; q += 8) {
    const std::uint32_t left = count - q;
    const unsigned k = left >= 8 ? 0xFFu : (1u << left) - 1u;
    const L x = L::load(k, ux + q), y = L::load(k, uy + q), z = L::load(k, uz + q);
    const L rx = L::all(rx0 + q) + lane;
    add_internal_chunk(k, rx, vry, vrz, vryz2, vreach, x, y, z, s.P0, s.P1, s.P2, s.L0, s.L1, s.L2);
  }
}

std::uint64_t bits(double x) {
  return std::bit_cast<std::uint64_t>(x);
}

TEST(LBMIX_OCTET_SUITE, VectorFormEqualsTheLaneModelBitForBit) {
  std::mt19937_64 rng(20261221);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), expo(-6.0, 2.0);
  std::uniform_int_distribution<int> runs_of(1, 12), count_of(1, 40);
  const double specials[] = {0.0, -0.0, std::numeric_limits<double>::denorm_min(), 1e300, -1e300, 1.0, -1.0};
  int distinct_order = 0; // trials whose sums a sequential order would change
  for (int trial = 0; trial < 4000; ++trial) {
    Sums<Oct> a;
    Sums<Model> b;
    const double reach = 1.0 + 8.0 * std::abs(unit(rng));
    const int runs = runs_of(rng);
    for (int r = 0; r < runs; ++r) {
      const auto count = std::uint32_t(count_of(rng));
      // 8 cells of room past the run, as a lattice line has: the masked lanes are not read.
      std::vector<double> u[3];
      for (auto& line : u) {
        line.resize(count + 8);
        for (double& x : line)
          x = trial % 7 == 0 && rng() % 5 == 0 ? specials[rng() % 7] : unit(rng) * std::pow(10.0, expo(rng));
      }
      const double rx0 = -reach - 2.0 + 4.0 * unit(rng), ry = reach * unit(rng), rz = reach * unit(rng);
      add_run(a, u[0].data(), u[1].data(), u[2].data(), count, rx0, ry, rz, reach);
      add_run(b, u[0].data(), u[1].data(), u[2].data(), count, rx0, ry, rz, reach);
    }
    const double got[6] = {a.P0.sum(), a.P1.sum(), a.P2.sum(), a.L0.sum(), a.L1.sum(), a.L2.sum()};
    const Model* m[6] = {&b.P0, &b.P1, &b.P2, &b.L0, &b.L1, &b.L2};
    for (int c = 0; c < 6; ++c) {
      ASSERT_EQ(bits(got[c]), bits(m[c]->sum()))
          << "trial " << trial << ", sum " << c << ": " << got[c] << " against the model's " << m[c]->sum();
      distinct_order += bits(m[c]->sequential_sum()) != bits(m[c]->sum());
    }
  }
  // The data tell orders of summation apart (the comparison above is not blind to them).
  EXPECT_GT(distinct_order, 1000);
}

TEST(LBMIX_OCTET_SUITE, MaskedLanesAddNothing) {
  // A run of 3 cells whose lanes past its end hold NaN: the masked lanes neither read nor add them.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> u(11, nan);
  u[0] = 0.25;
  u[1] = -0.5;
  u[2] = 0.125;
  Sums<Oct> a;
  add_run(a, u.data(), u.data(), u.data(), 3, -1.0, 0.5, 0.25, 6.5);
  for (double x : {a.P0.sum(), a.P1.sum(), a.P2.sum(), a.L0.sum(), a.L1.sum(), a.L2.sum()})
    EXPECT_TRUE(std::isfinite(x));
  // phi = 1 at all three cells (well inside the reach): P0 is the plain sum.
  EXPECT_EQ(a.P0.sum(), 0.25 - 0.5 + 0.125);
}

#ifdef LBMIX_OCTET_EXPECT_BITS
// The form this file was built for is the one it tests (the build's flags took effect).
TEST(LBMIX_OCTET_SUITE, BuiltForTheExpectedForm) {
  EXPECT_EQ(oct_vector_bits, LBMIX_OCTET_EXPECT_BITS);
}
#endif

} // namespace
#else
TEST(LBMIX_OCTET_SUITE, NoVectorForm) {
  GTEST_SKIP() << "built without AVX-512 or AVX2 with FMA: cells summed one by one";
}
#endif
