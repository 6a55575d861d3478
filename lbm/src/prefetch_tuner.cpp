#include "lbm/prefetch_tuner.hpp"

#include <cstddef>

namespace lbmix::lbm {

int PrefetchTuner::distance(int parity) const {
  const Parity& p = p_[parity & 1];
  if (p.sample < round_steps)
    return candidates[std::size_t(p.sample) % candidates.size()];
  return p.chosen;
}

void PrefetchTuner::record(int parity, double seconds) {
  Parity& p = p_[parity & 1];
  if (p.sample >= round_steps) {
    if (++p.since >= retune_after) {
      p.sample = 0;
      p.since = 0;
    }
    return;
  }
  const std::size_t k = std::size_t(p.sample) % candidates.size();
  if (p.sample < int(candidates.size()) || seconds < p.best[k])
    p.best[k] = seconds;
  if (++p.sample < round_steps)
    return;
  std::size_t best = 0;
  for (std::size_t c = 1; c < candidates.size(); ++c)
    if (p.best[c] < p.best[best])
      best = c;
  p.chosen = candidates[best];
  ++p.rounds;
}

} // namespace lbmix::lbm
