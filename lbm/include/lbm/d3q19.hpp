#pragma once
// The D3Q19 velocity set (Qian, d'Humieres & Lallemand 1992): one rest velocity, six face
// neighbours, twelve edge neighbours. Directions come in opposite pairs (2k-1, 2k) so that
// opposite(i) is a cheap table look-up and TRT can work on pairs.
#include <array>
#include <cstdint>

namespace lbmix::lbm::d3q19 {

inline constexpr int Q = 19;

inline constexpr std::array<std::array<int, 3>, Q> c = {{{0, 0, 0},
                                                         {1, 0, 0},
                                                         {-1, 0, 0},
                                                         {0, 1, 0},
                                                         {0, -1, 0},
                                                         {0, 0, 1},
                                                         {0, 0, -1},
                                                         {1, 1, 0},
                                                         {-1, -1, 0},
                                                         {1, -1, 0},
                                                         {-1, 1, 0},
                                                         {1, 0, 1},
                                                         {-1, 0, -1},
                                                         {1, 0, -1},
                                                         {-1, 0, 1},
                                                         {0, 1, 1},
                                                         {0, -1, -1},
                                                         {0, 1, -1},
                                                         {0, -1, 1}}};

inline constexpr std::array<int, Q> opposite = {0, 2,  1,  4,  3,  6,  5,  8,  7, 10,
                                                9, 12, 11, 14, 13, 16, 15, 18, 17};

inline constexpr std::array<double, Q> w = {
    1.0 / 3,  1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 18, 1.0 / 36, 1.0 / 36, 1.0 / 36,
    1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36, 1.0 / 36};

// Speed of sound squared, c_s^2 = 1/3 in lattice units.
inline constexpr double cs2 = 1.0 / 3.0;

} // namespace lbmix::lbm::d3q19
