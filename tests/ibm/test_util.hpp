#pragma once
// Helpers shared by the ibm tests: a portable deterministic random source (the standard
// distributions are implementation-defined) and a few vector sums.
#include "ibm/grid_view.hpp"
#include "ibm/markers.hpp"

#include <cstdint>

namespace lbmix::ibm::test {

// SplitMix64 (Steele, Lea & Flood 2014): uniform doubles in [0, 1), identical on every platform.
class Random {
public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double a, double b) { return a + (b - a) * uniform(); }

private:
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  std::uint64_t state_;
};

template <class Real>
void fill_random(Grid<Real>& g, Random& rng, double amplitude) {
  for (int d = 0; d < 3; ++d)
    for (auto& v : g.u[d])
      v = static_cast<Real>(rng.uniform(-amplitude, amplitude));
}

} // namespace lbmix::ibm::test
