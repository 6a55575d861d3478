// A cell's update does not depend on where it lies in its row: shifting the whole state along a
// periodic x axis shifts the result, bit for bit. The row loops compute a row's cells in whole
// vectors, in the loops' tails, or packed into vectors of their own (row_lanes.hpp: at odd time a
// row's face cells and interior tail, at even time the cells before its first 64-byte boundary and
// its tail); any difference of arithmetic between these paths, or a cell computed in the wrong
// lane, would break it.
#include "lbm/lattice.hpp"

#include <cstring>
#include <gtest/gtest.h>
#include <vector>

using namespace lbmix::lbm;
using d3q19::Q;

namespace {

// Populations (and the velocity of the last collision) of every cell after `steps` steps from a
// deterministic random state whose cell (x, y, z) holds the values generated for
// ((x + shift) mod nx, y, z), with the same force field (if any) shifted alike.
template <class Real>
std::vector<Real> run_shifted(const LatticeConfig& cfg, int shift, int steps) {
  Lattice<Real> lat(cfg);
  const std::size_t nx = std::size_t(cfg.size[0]);
  unsigned s = 2024;
  auto rnd = [&] {
    s = s * 1103515245u + 12345u;
    return double((s >> 8) & 0xffff) / 65536.0 - 0.5;
  };
  for (std::size_t c0 = 0; c0 < lat.cells(); ++c0) {
    const std::size_t x0 = c0 % nx;
    const std::size_t c = c0 - x0 + (x0 + nx - std::size_t(shift) % nx) % nx;
    for (int a = 0; a < 3; ++a) {
      const double F = 2e-3 * rnd();
      if (cfg.with_force)
        lat.force(a)[c] = Real(F);
    }
    Real g[Q];
    for (int i = 0; i < Q; ++i)
      g[i] = Real(d3q19::w[i] * (1.0 + 0.2 * rnd()));
    lat.set_populations(c, g);
  }
  for (int t = 0; t < steps; ++t)
    lat.step();
  std::vector<Real> out;
  out.reserve(lat.cells() * (Q + 3));
  for (std::size_t c = 0; c < lat.cells(); ++c) {
    Real g[Q];
    lat.populations(c, g);
    out.insert(out.end(), g, g + Q);
    for (int a = 0; a < 3; ++a)
      out.push_back(lat.velocity(a)[c]);
  }
  return out;
}

template <class Real>
void expect_translation_invariant_once(const LatticeConfig& cfg, int steps) {
  const auto base = run_shifted<Real>(cfg, 0, steps);
  const std::size_t nx = std::size_t(cfg.size[0]), per = Q + 3;
  for (int shift : {1, 3, 5, 7, 8}) {
    const auto moved = run_shifted<Real>(cfg, shift, steps);
    for (std::size_t c = 0; c < moved.size() / per; ++c) {
      const std::size_t x = c % nx;
      const std::size_t from = c - x + (x + std::size_t(shift)) % nx; // cell c holds base's cell x + shift
      ASSERT_EQ(0, std::memcmp(&moved[c * per], &base[from * per], per * sizeof(Real)))
          << "nx " << nx << " shift " << shift << " cell " << c;
    }
  }
}

// For each of the step's four kernels (with and without the force field, with and without storing
// the velocity).
template <class Real>
void expect_translation_invariant(LatticeConfig cfg, int steps) {
  for (const bool force : {true, false})
    for (const bool store : {true, false}) {
      cfg.with_force = force;
      cfg.store_velocity = store;
      expect_translation_invariant_once<Real>(cfg, steps);
    }
}

LatticeConfig box(int nx, CollisionKind kind) {
  LatticeConfig cfg;
  cfg.size = {nx, 4, 3};
  cfg.collision.tau = 0.62;
  cfg.collision.kind = kind;
  // Moving walls on y and z: the rows on those faces carry wall terms on some links, the others
  // none.
  cfg.boundaries.faces[YMinus].type = cfg.boundaries.faces[YPlus].type = FaceType::Wall;
  cfg.boundaries.faces[YPlus].velocity = {0.04, 0.0, -0.01};
  cfg.boundaries.faces[ZMinus].type = cfg.boundaries.faces[ZPlus].type = FaceType::Wall;
  cfg.boundaries.faces[ZMinus].velocity = {-0.02, 0.01, 0.0};
  return cfg;
}

// Row lengths from all-leftover rows to several whole vectors plus every tail length, for 8
// (double) and 16 (float) cells a vector; 3 steps: both parities (even, odd, even).
TEST(RowInvariance, DoubleTrtAndMrt) {
  for (int nx : {3, 7, 9, 10, 13, 17, 24, 26})
    for (auto kind : {CollisionKind::TRT, CollisionKind::MRT})
      expect_translation_invariant<double>(box(nx, kind), 3);
}

TEST(RowInvariance, FloatTrtAndMrt) {
  for (int nx : {3, 11, 17, 18, 25, 33, 40})
    for (auto kind : {CollisionKind::TRT, CollisionKind::MRT})
      expect_translation_invariant<float>(box(nx, kind), 3);
}

} // namespace
