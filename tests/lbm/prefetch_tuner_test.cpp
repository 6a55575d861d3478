// The prefetch tuner's bookkeeping (prefetch_tuner.hpp) from made-up step times: which distance
// each step takes, what a round chooses, and when the next round begins.
#include "lbm/prefetch_tuner.hpp"

#include <gtest/gtest.h>
#include <map>

using namespace lbmix::lbm;

namespace {
constexpr int n_candidates = int(PrefetchTuner::candidates.size());

// Steps both parities alternately (as the lattice does) for `steps` steps; `time(parity, bytes,
// sample)` gives each step's seconds. Returns the distances taken, per parity.
template <class Fn>
std::array<std::vector<int>, 2> drive(PrefetchTuner& t, int steps, Fn&& time) {
  std::array<std::vector<int>, 2> taken;
  for (int s = 0; s < steps; ++s) {
    const int parity = s % 2;
    const int d = t.distance(parity);
    taken[parity].push_back(d);
    t.record(parity, time(parity, d, int(taken[parity].size()) - 1));
  }
  return taken;
}
} // namespace

TEST(PrefetchTuner, ARoundTimesEveryCandidateInTurnThenKeepsTheFastest) {
  PrefetchTuner t;
  EXPECT_TRUE(t.tuning(0));
  EXPECT_EQ(t.chosen(0), -1);
  // Even time fastest at 128 B, odd time at 512 B.
  const std::map<int, double> even{{0, 1.3}, {64, 1.2}, {128, 1.0}, {256, 1.1}, {512, 1.4}};
  const std::map<int, double> odd{{0, 2.2}, {64, 2.0}, {128, 1.9}, {256, 1.8}, {512, 1.7}};
  const auto taken = drive(t, PrefetchTuner::tuning_steps, [&](int parity, int bytes, int) {
    return parity == 0 ? even.at(bytes) : odd.at(bytes);
  });
  for (int p = 0; p < 2; ++p) {
    ASSERT_EQ(int(taken[p].size()), PrefetchTuner::round_steps);
    for (int k = 0; k < PrefetchTuner::round_steps; ++k)
      EXPECT_EQ(taken[p][k], PrefetchTuner::candidates[k % n_candidates]) << p << " " << k;
    EXPECT_FALSE(t.tuning(p));
    EXPECT_EQ(t.rounds(p), 1);
  }
  EXPECT_EQ(t.chosen(0), 128);
  EXPECT_EQ(t.chosen(1), 512);
  EXPECT_EQ(t.distance(0), 128);
  EXPECT_EQ(t.distance(1), 512);
}

// A candidate's figure is its shortest step of the round: one slow spell does not decide.
TEST(PrefetchTuner, TheShortestStepOfEachCandidateCounts) {
  PrefetchTuner t;
  drive(t, PrefetchTuner::tuning_steps, [](int, int bytes, int sample) {
    if (bytes == 256)
      return sample < n_candidates ? 5.0 : 0.9; // slow in its first pass only
    return bytes == 0 ? 1.0 : 1.5;
  });
  EXPECT_EQ(t.chosen(0), 256);
  EXPECT_EQ(t.chosen(1), 256);
}

// After retune_after steps of a parity at its choice, a new round begins and may choose anew.
TEST(PrefetchTuner, ANewRoundFollowsAfterRetuneAfterSteps) {
  PrefetchTuner t;
  bool later = false;
  auto time = [&](int, int bytes, int) { return (later ? bytes == 0 : bytes == 64) ? 1.0 : 2.0; };
  drive(t, PrefetchTuner::tuning_steps, time);
  ASSERT_EQ(t.chosen(0), 64);
  later = true; // the machine changed
  drive(t, 2 * int(PrefetchTuner::retune_after) - 2, time);
  EXPECT_FALSE(t.tuning(0));
  EXPECT_EQ(t.distance(0), 64); // one step short of the next round
  drive(t, 2, time);
  EXPECT_TRUE(t.tuning(0));
  EXPECT_TRUE(t.tuning(1));
  EXPECT_EQ(t.distance(0), PrefetchTuner::candidates[0]);
  EXPECT_EQ(t.chosen(0), 64); // until the round ends
  drive(t, PrefetchTuner::tuning_steps, time);
  EXPECT_EQ(t.chosen(0), 0);
  EXPECT_EQ(t.chosen(1), 0);
  EXPECT_EQ(t.rounds(0), 2);
}

// Equal times: the first candidate of the list (no prefetch) is kept.
TEST(PrefetchTuner, TiesKeepTheFirstCandidate) {
  PrefetchTuner t;
  drive(t, PrefetchTuner::tuning_steps, [](int, int, int) { return 1.0; });
  EXPECT_EQ(t.chosen(0), PrefetchTuner::candidates[0]);
}
