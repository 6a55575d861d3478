// Cell-list neighbour search against the O(N^2) search over all periodic images.
#include "particles/neighbour_search.hpp"

#include "particles/placement.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <omp.h>
#include <tuple>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
auto key(const lp::NeighbourPair& p) {
  return std::make_tuple(p.i, p.j, p.image[0], p.image[1], p.image[2]);
}

void compare(std::size_t n, const lp::Box& box, double cutoff, std::uint64_t seed, std::size_t min_pairs) {
  lp::Random rng(seed);
  std::vector<Vector3d> x(n);
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = rng.uniform(0.3, 1.0); // polydisperse
    for (int k = 0; k < 3; ++k)
      x[i][k] = rng.uniform(box.lo[k], box.hi[k]);
  }
  lp::NeighbourSearch ns;
  ns.build(x, a, box, cutoff);
  std::vector<lp::NeighbourPair> got(ns.pairs().begin(), ns.pairs().end());
  auto want = lp::brute_force_pairs(x, a, box, cutoff);
  auto less = [](const auto& p, const auto& q) { return key(p) < key(q); };
  std::sort(got.begin(), got.end(), less);
  std::sort(want.begin(), want.end(), less);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t k = 0; k < got.size(); ++k)
    EXPECT_EQ(key(got[k]), key(want[k]));
  EXPECT_GE(got.size(), min_pairs); // the case is not trivially empty
  // Adjacency lists: every pair appears in both of its spheres' lists.
  std::size_t total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::uint32_t pid : ns.pairs_of(i)) {
      const auto& p = ns.pairs()[pid];
      EXPECT_TRUE(p.i == i || p.j == i);
    }
    total += ns.pairs_of(i).size();
  }
  EXPECT_EQ(total, 2 * got.size());
}
} // namespace

TEST(NeighbourSearch, AgreesWithBruteForceWalledBox) {
  compare(800, lp::Box::walls(Vector3d(-0.5, -0.5, -0.5), Vector3d(19.5, 14.5, 9.5)), 0.3, 1, 500);
}

TEST(NeighbourSearch, AgreesWithBruteForcePeriodicBox) {
  compare(800, lp::Box::periodic_box(Vector3d(0, 0, 0), Vector3d(20, 15, 10)), 0.3, 2, 500);
}

TEST(NeighbourSearch, AgreesWithBruteForceMixedBox) {
  compare(600, lp::Box{Vector3d(-0.5, -0.5, -0.5), Vector3d(15.5, 11.5, 9.5), {true, false, true}}, 0.5, 3,
          300);
}

TEST(NeighbourSearch, AgreesWithBruteForceOneAndTwoCellPeriodicAxes) {
  // Reach 2 * 1.0 + 0.2 = 2.2: an axis of 3 gives one cell, of 5 two cells; the same two spheres can
  // then be neighbours through two different images.
  compare(40, lp::Box{Vector3d::Zero(), Vector3d(3.0, 5.0, 12.0), {true, true, false}}, 0.2, 4, 20);
}

TEST(NeighbourSearch, RejectsPeriodicBoxShorterThanTheReach) {
  std::vector<Vector3d> x{Vector3d(0.5, 0.5, 0.5)};
  std::vector<double> a{1.0};
  lp::NeighbourSearch ns;
  EXPECT_THROW(ns.build(x, a, lp::Box::periodic_box(Vector3d::Zero(), Vector3d::Constant(2.0)), 0.1),
               std::invalid_argument);
}

TEST(NeighbourSearch, TheSamePairsInTheSameOrderForAnyThreadCount) {
  // Many spheres search in parallel, each thread a range of i: the joined list must be the serial
  // one, pair by pair (the lubrication sweep runs in pair order).
  const lp::Box box{Vector3d(-0.5, -0.5, -0.5), Vector3d(29.5, 24.5, 19.5), {true, false, false}};
  lp::Random rng(7);
  const std::size_t n = 3000;
  std::vector<Vector3d> x(n);
  std::vector<double> a(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = rng.uniform(0.3, 0.9);
    for (int k = 0; k < 3; ++k)
      x[i][k] = rng.uniform(box.lo[k], box.hi[k]);
  }
  const int before = omp_get_max_threads();
  std::vector<std::vector<lp::NeighbourPair>> lists;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    lp::NeighbourSearch ns;
    ns.build(x, a, box, 0.4);
    lists.emplace_back(ns.pairs().begin(), ns.pairs().end());
  }
  omp_set_num_threads(before);
  ASSERT_GT(lists[0].size(), 3000u);
  for (std::size_t t = 1; t < lists.size(); ++t) {
    ASSERT_EQ(lists[t].size(), lists[0].size()) << t + 1 << " threads";
    for (std::size_t k = 0; k < lists[0].size(); ++k)
      ASSERT_EQ(key(lists[t][k]), key(lists[0][k])) << t + 1 << " threads, pair " << k;
  }
  // The serial order: by i, and every i's pairs together.
  for (std::size_t k = 1; k < lists[0].size(); ++k)
    ASSERT_LE(lists[0][k - 1].i, lists[0][k].i) << k;
}
