#pragma once
// The software prefetch distance of the fluid step chosen from the step's own timings
// (LatticeConfig::prefetch_bytes = prefetch_auto, the default). The best distance depends on the
// machine, not on the case: on the AMD EPYC kind with AVX-512 (Zen 5) 256 B ahead was best and the
// neighbour step ran 2.2-2.4 times slower without; on an AMD EPYC without AVX-512 (family 25)
// 128 B ran the local (even) step 9-30 % and the neighbour (odd) step 1-24 % faster than 256 B
// (152^3 double lattices stepped in turn, one step each, in 7 runs, with and without a force). The
// distance changes where the step looks ahead, never what it computes: every choice gives the same
// bits, so choosing it from timings keeps the results independent of the machine's noise.
//
// Each parity of the AA pattern (even: the local step, odd: the neighbour step) is tuned on its
// own: a round times `passes` steps at each candidate, the candidates in turn (so that a slow or
// fast spell of a shared machine falls on all of them alike), and keeps the candidate of the
// shortest step; after `retune_after` steps of that parity at the choice a new round begins (the
// machine's spells change over a long run). Pure bookkeeping, no clock: the lattice times its
// steps and reports them here.
#include <array>

namespace lbmix::lbm {

class PrefetchTuner {
public:
  static constexpr std::array<int, 5> candidates{0, 64, 128, 256, 512}; // bytes ahead
  static constexpr int passes = 3;
  static constexpr long long retune_after = 2000;
  // Steps of one parity in a round, and of both parities together.
  static constexpr int round_steps = int(candidates.size()) * passes;
  static constexpr int tuning_steps = 2 * round_steps;

  // The distance (bytes) for the next step of this parity (0: even time, 1: odd time).
  int distance(int parity) const;
  // The step of this parity just taken at distance(parity) took `seconds`.
  void record(int parity, double seconds);
  // Whether this parity is in a round (its next step times a candidate).
  bool tuning(int parity) const { return p_[parity & 1].sample < round_steps; }
  // Whether either parity is (a lattice's steps alternate them: step until both have their choice).
  bool tuning() const { return tuning(0) || tuning(1); }
  // The distance the last round chose; -1 before the first round ended.
  int chosen(int parity) const { return p_[parity & 1].chosen; }
  // Rounds completed for this parity.
  int rounds(int parity) const { return p_[parity & 1].rounds; }

private:
  struct Parity {
    int sample = 0; // the next sample of the round (round_steps: the round is over)
    std::array<double, candidates.size()> best{}; // the shortest step of each candidate this round
    int chosen = -1;                              // bytes
    long long since = 0;                          // steps at the choice since the round ended
    int rounds = 0;
  };
  std::array<Parity, 2> p_;
};

} // namespace lbmix::lbm
