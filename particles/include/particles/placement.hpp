#pragma once
// Random initial states: a seeded, platform-independent random source and random sequential
// addition (RSA) of non-overlapping spheres. Used by the bed generator and the granular-gas bench.
#include "particles/box.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

namespace lbmix::particles {

// mt19937_64 with its own conversions (the standard distributions differ between libraries), so a
// seed gives the same numbers everywhere.
class Random {
public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; } // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal();                      // standard normal (Box-Muller)
  std::uint64_t below(std::uint64_t n); // uniform in [0, n), n > 0
  template <class T>
  void shuffle(std::vector<T>& v) { // Fisher-Yates
    for (std::size_t i = v.size(); i > 1; --i)
      std::swap(v[i - 1], v[below(i)]);
  }

private:
  std::mt19937_64 engine_;
};

// What random_sequential_addition throws when the spheres do not fit (callers turn it into their
// own message about their inputs).
struct PlacementError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Places spheres of the given radii, in order, at uniformly random centres in the region
// [region_lo, region_hi] (intersected with the positions where the sphere fits between the walls
// of `box`; periodic axes wrap), each clear of all earlier ones by at least `min_gap` (periodic
// images included). Throws PlacementError if a sphere finds no place in `max_attempts` tries
// (the region is too full: RSA jams near a packing fraction of 0.38).
std::vector<Eigen::Vector3d> random_sequential_addition(std::span<const double> radii, const Box& box,
                                                        const Eigen::Vector3d& region_lo,
                                                        const Eigen::Vector3d& region_hi, Random& rng,
                                                        double min_gap = 0.0, int max_attempts = 100000);

} // namespace lbmix::particles
