// Lattice::step(VelocitySample): the velocity at the masked cells, sampled inside the step plane by
// plane, must be bit for bit what step() followed by the masked compute_macroscopic gives, for both
// parities, walls and periodic faces, the fused path (blocks of planes per thread) and the fallback
// (too few planes), on one and two threads; cells outside the mask keep their velocity, or, with
// whole_chunks, either keep it or hold their own (that of the whole field with the sample's force).
// With a reset mask the step consumes the force where the reset bit is set, the same bits as a
// reset after it.
#include "lbm/lattice.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

using namespace lbmix::lbm;

namespace {

struct Case {
  LatticeConfig cfg;
  std::vector<std::uint8_t> mask;
  std::array<double, 3> force{1e-4, -2e-4, 3e-5};
};

// Random populations near rest and a random force field that equals `force` on the mask (or,
// with force_on_mask false, is random everywhere), in double or float.
template <class Real = double>
void prepare(Lattice<Real>& lat, const Case& c, std::uint32_t seed, bool force_on_mask = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.02, 0.02), r(0.98, 1.02), fr(-1e-4, 1e-4);
  for (std::size_t idx = 0; idx < lat.cells(); ++idx)
    for (int a = 0; a < 3; ++a)
      lat.force(a)[idx] = force_on_mask && c.mask[idx] ? Real(c.force[a]) : Real(fr(rng));
  std::vector<Macroscopic<Real>> m(lat.cells());
  for (auto& v : m)
    v = {Real(r(rng)), {Real(u(rng)), Real(u(rng)), Real(u(rng))}};
  lat.initialise([&](int x, int y, int z) { return m[lat.index(x, y, z)]; });
}

// A mask of random balls and single cells (faces and edges included).
std::vector<std::uint8_t> random_mask(const std::array<int, 3>& n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const std::size_t cells = std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]);
  std::vector<std::uint8_t> mask(cells, 0);
  auto at = [&](int x, int y, int z) -> std::uint8_t& {
    return mask[x + n[0] * (y + std::size_t(n[1]) * z)];
  };
  for (int b = 0; b < 6; ++b) {
    const double cx = std::uniform_real_distribution<double>(0, n[0])(rng),
                 cy = std::uniform_real_distribution<double>(0, n[1])(rng),
                 cz = std::uniform_real_distribution<double>(0, n[2])(rng), R = 3.5;
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x)
          if ((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <= R * R)
            at(x, y, z) = 1;
  }
  // Corners and face cells, which go through the boundary rules at odd time.
  at(0, 0, 0) = at(n[0] - 1, n[1] - 1, n[2] - 1) = at(0, n[1] / 2, n[2] - 1) = at(n[0] - 1, 0, n[2] / 2) = 1;
  return mask;
}

void expect_same_sample(const Case& c, int threads, int steps, bool whole_chunks = false) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Lattice<double> fused(c.cfg), reference(c.cfg);
  prepare(fused, c, 7);
  prepare(reference, c, 7);
  Lattice<double>::VelocitySample sample{c.mask.data(), c.force, 1.0};
  sample.whole_chunks = whole_chunks;
  const std::vector<std::uint8_t> all(fused.cells(), 1);
  std::vector<double> own[3], saved_force[3];
  for (int s = 0; s < steps; ++s) {
    for (int a = 0; a < 3; ++a)
      for (std::size_t idx = 0; idx < fused.cells(); ++idx)
        fused.velocity(a)[idx] = reference.velocity(a)[idx] = -7.0; // a sentinel off the mask
    fused.step(sample);
    reference.step();
    if (whole_chunks) {
      // Every cell's own velocity with the sample's force: the values whole chunks may store off
      // the mask.
      for (int a = 0; a < 3; ++a) {
        own[a].assign(fused.cells(), 0.0);
        saved_force[a].assign(reference.force(a), reference.force(a) + fused.cells());
      }
      reference.fill_force(c.force);
      reference.compute_macroscopic(nullptr, own[0].data(), own[1].data(), own[2].data(), all.data(), 1.0);
      for (int a = 0; a < 3; ++a)
        std::copy(saved_force[a].begin(), saved_force[a].end(), reference.force(a));
    }
    reference.compute_macroscopic(nullptr, reference.velocity(0), reference.velocity(1),
                                  reference.velocity(2), c.mask.data(), 1.0);
    std::size_t off_mask_touched = 0, off_mask_wrong = 0, differ = 0;
    for (int a = 0; a < 3; ++a)
      for (std::size_t idx = 0; idx < fused.cells(); ++idx) {
        const double x = fused.velocity(a)[idx], y = reference.velocity(a)[idx];
        if (c.mask[idx]) {
          if (std::memcmp(&x, &y, sizeof x) != 0)
            ++differ;
        } else if (x != -7.0) {
          ++off_mask_touched;
          if (whole_chunks && std::memcmp(&x, &own[a][idx], sizeof x) != 0)
            ++off_mask_wrong;
        }
      }
    EXPECT_EQ(differ, 0u) << "step " << s << ", " << threads << " threads";
    if (whole_chunks) {
      EXPECT_EQ(off_mask_wrong, 0u) << "step " << s;
      if (s == 0) {
        EXPECT_GT(off_mask_touched, 0u) << "the chunks were stored whole";
      }
    } else
      EXPECT_EQ(off_mask_touched, 0u) << "step " << s;
    for (int slot = 0; slot < d3q19::Q; ++slot)
      ASSERT_EQ(std::memcmp(fused.storage(slot), reference.storage(slot), fused.cells() * sizeof(double)), 0)
          << "populations differ after step " << s;
  }
  omp_set_num_threads(saved);
}

Case make_case(std::array<int, 3> n, bool walls) {
  Case c;
  c.cfg.size = n;
  c.cfg.with_force = true;
  c.cfg.store_velocity = false;
  c.cfg.collision.tau = 0.509;
  if (walls) {
    c.cfg.boundaries.faces[YMinus].type = c.cfg.boundaries.faces[YPlus].type = FaceType::Wall;
    c.cfg.boundaries.faces[ZMinus].type = c.cfg.boundaries.faces[ZPlus].type = FaceType::Wall;
    c.cfg.boundaries.faces[ZPlus].velocity = {0.01, 0.0, 0.0};
  }
  c.mask = random_mask(n, 11);
  return c;
}

} // namespace

// 40 x 36 x 26 = 37 440 cells: above the lattice's threshold for threads, so the fused path.
TEST(VelocitySample, FusedEqualsStepThenMaskedMomentsPeriodic) {
  const Case c = make_case({40, 36, 26}, false);
  for (const bool whole : {false, true}) {
    expect_same_sample(c, 1, 3, whole);
    expect_same_sample(c, 2, 3, whole);
  }
}

TEST(VelocitySample, FusedEqualsStepThenMaskedMomentsWalls) {
  const Case c = make_case({40, 36, 26}, true);
  for (const bool whole : {false, true}) {
    expect_same_sample(c, 2, 3, whole);
    expect_same_sample(c, 3, 2, whole); // blocks of 8 and 9 planes
  }
}

// Rows of 37 cells: their starts at every offset from a cache line (the chunks start on the lines
// after a row's first, overlapping it), with walls and periodic faces (37 x 33 x 31 = 37 851 cells:
// the fused path, against the step then the masked sampling); besides the random balls every third
// row whole, and in every row one cell, its x moving on from row to row. (That the masked sampling
// covers every cell at every offset, against the cell-by-cell moments: rows of 9 and 17 cells in
// MaskedMomentsEqualTheCellByCellMomentsOnEveryFace below.)
TEST(VelocitySample, RowsOffTheCacheLines) {
  for (const bool walls : {false, true}) {
    Case c = make_case({37, 33, 31}, walls);
    for (int z = 0; z < 31; ++z)
      for (int y = 0; y < 33; ++y)
        for (int x = 0; x < 37; ++x)
          if ((y + z) % 3 == 0 || x == (y + 7 * z) % 37)
            c.mask[x + 37 * (y + std::size_t(33) * z)] = 1;
    for (const bool whole : {false, true}) {
      expect_same_sample(c, 1, 2, whole);
      expect_same_sample(c, 2, 3, whole);
    }
  }
}

// Few planes for the threads (fallback) and a small lattice (one thread).
TEST(VelocitySample, FallbackPathsAgree) {
  for (const bool whole : {false, true}) {
    expect_same_sample(make_case({120, 60, 6}, true), 2, 2, whole);
    expect_same_sample(make_case({12, 10, 9}, false), 2, 2, whole);
  }
}

// The step with `reset`: the populations and the sample of a step with the force as it was (the
// reset comes after the collision used it), then the force equal to the sample's at the cells with
// the reset bit, the bit cleared there, every other byte and force untouched.
void expect_reset_after_use(const Case& c, int threads) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  Lattice<double> with(c.cfg), reference(c.cfg);
  prepare(with, c, 3);
  prepare(reference, c, 3);
  // Sample bit 1 on the case's mask, reset bit on another set of balls (overlapping it in part).
  std::vector<std::uint8_t> mask(c.mask.size());
  const auto other = random_mask(c.cfg.size, 29);
  std::size_t resets = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    mask[i] = std::uint8_t((c.mask[i] ? 1 : 0) | (other[i] ? Lattice<double>::kResetBit : 0));
    resets += other[i] ? 1 : 0;
  }
  ASSERT_GT(resets, 100u);
  const std::vector<std::uint8_t> before = mask;
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 3; ++a)
      std::fill(with.velocity(a), with.velocity(a) + with.cells(), -7.0); // a sentinel off the sample
    with.step({mask.data(), c.force, 1.0, 1, mask.data()});
    reference.step({before.data(), c.force, 1.0, 1, nullptr});
    if (s == 0)
      for (std::size_t i = 0; i < mask.size(); ++i)
        if (before[i] & Lattice<double>::kResetBit)
          for (int a = 0; a < 3; ++a)
            reference.force(a)[i] = c.force[std::size_t(a)];
    for (std::size_t i = 0; i < mask.size(); ++i)
      ASSERT_EQ(int(mask[i]), int(before[i] & ~Lattice<double>::kResetBit)) << "mask byte " << i;
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(std::memcmp(with.force(a), reference.force(a), with.cells() * sizeof(double)), 0)
          << "force " << a << " after step " << s << ", " << threads << " threads";
      for (std::size_t i = 0; i < mask.size(); ++i)
        if (c.mask[i]) {
          ASSERT_EQ(std::memcmp(&with.velocity(a)[i], &reference.velocity(a)[i], sizeof(double)), 0)
              << "sampled velocity at " << i;
        } else {
          // Cells with the reset bit alone (or no bit) are not sampled: bits selects the sample.
          ASSERT_EQ(with.velocity(a)[i], -7.0) << "velocity written off the sample at " << i;
        }
    }
    for (int slot = 0; slot < d3q19::Q; ++slot)
      ASSERT_EQ(std::memcmp(with.storage(slot), reference.storage(slot), with.cells() * sizeof(double)), 0)
          << "populations differ after step " << s;
  }
  omp_set_num_threads(saved);
}

TEST(VelocitySample, ResetConsumesTheForceAfterTheCollisionUsedIt) {
  expect_reset_after_use(make_case({40, 36, 26}, false), 1); // fused
  expect_reset_after_use(make_case({40, 36, 26}, true), 2);  // fused, walls, blocks per thread
  expect_reset_after_use(make_case({120, 60, 6}, true), 2);  // fallback: too few planes
  expect_reset_after_use(make_case({12, 10, 9}, false), 2);  // small: one thread
}

// The masked moments of every cell (density too) against macroscopic(), in double and float, at
// both parities: periodic faces, walls on y and z, walls on every face; rows of 14, 9 and 17 cells
// (the sampling takes rows of at least 8 interior cells in chunks of 8, the last chunk overlapping
// the one before, shorter rows in vectorised spans; face cells through their class's links).
template <class Real>
void expect_masked_moments_equal(const std::array<int, 3>& n, int walls) {
  Case c = make_case(n, walls > 0);
  if (walls == 2) {
    c.cfg.boundaries.faces[XMinus].type = c.cfg.boundaries.faces[XPlus].type = FaceType::Wall;
    c.cfg.boundaries.faces[XMinus].velocity = {0.0, 0.02, -0.01};
  }
  std::fill(c.mask.begin(), c.mask.end(), std::uint8_t(1));
  Lattice<Real> lat(c.cfg);
  prepare(lat, c, 5, false);
  std::vector<Real> v[4];
  for (auto& a : v)
    a.assign(lat.cells(), Real(0));
  for (int s = 0; s < 3; ++s) {
    // Weight 1/2: macroscopic()'s velocity; weight 1: plus F/(2 rho), as the sampling adds it.
    for (const double weight : {0.5, 1.0}) {
      lat.compute_macroscopic(v[3].data(), v[0].data(), v[1].data(), v[2].data(), c.mask.data(), weight);
      for (std::size_t idx = 0; idx < lat.cells(); ++idx) {
        const auto m = lat.macroscopic(idx);
        ASSERT_EQ(std::memcmp(&v[3][idx], &m.rho, sizeof(Real)), 0)
            << "density, cell " << idx << " after " << s << " steps, walls " << walls << ", nx " << n[0];
        for (int a = 0; a < 3; ++a) {
          const Real expected = weight == 0.5 ? m.u[a] : Real(m.u[a] + Real(0.5) * lat.force(a)[idx] / m.rho);
          ASSERT_EQ(std::memcmp(&v[a][idx], &expected, sizeof(Real)), 0)
              << "cell " << idx << " axis " << a << " after " << s << " steps, walls " << walls << ", nx "
              << n[0] << ", weight " << weight;
        }
      }
    }
    lat.step();
  }
}

TEST(VelocitySample, MaskedMomentsEqualTheCellByCellMomentsOnEveryFace) {
  for (const int walls : {0, 1, 2}) // periodic; walls on y and z; walls on every face
    for (const auto& n :
         {std::array<int, 3>{14, 11, 9}, std::array<int, 3>{9, 10, 8}, std::array<int, 3>{17, 9, 8}}) {
      expect_masked_moments_equal<double>(n, walls);
      expect_masked_moments_equal<float>(n, walls);
    }
}

TEST(VelocitySample, NeedsAMask) {
  LatticeConfig cfg;
  cfg.size = {8, 8, 8};
  Lattice<double> lat(cfg);
  EXPECT_THROW(lat.step(Lattice<double>::VelocitySample{}), std::invalid_argument);
}
