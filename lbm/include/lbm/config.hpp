#pragma once
// Method configuration of the fluid solver as value types with enumerated choices (style.md #6).
#include <array>
#include <string>
#include <string_view>

namespace lbmix::lbm {

// Collision operators. BGK: single relaxation time. TRT: two relaxation times (Ginzburg 2008), the
// odd rate set by the "magic" parameter Lambda = (1/w+ - 1/2)(1/w- - 1/2). MRT: the D3Q19 multiple
// relaxation time operator of d'Humieres et al. (2002) in the orthogonal moment basis.
enum class CollisionKind { BGK, TRT, MRT };

std::string_view to_string(CollisionKind k);
// Parses "bgk", "trt", "mrt"; throws std::invalid_argument listing the accepted names.
CollisionKind collision_from_string(std::string_view name);

// Relaxation rates of the non-hydrodynamic MRT moments (d'Humieres et al. 2002; the shear rate
// always follows from tau), defaults from that paper; s_e sets the bulk viscosity
// nu_b = (2/9)(1/s_e - 1/2).
struct MrtRates {
  double s_e = 1.19;  // energy (bulk viscosity)
  double s_eps = 1.4; // energy square
  double s_q = 1.2;   // energy flux
  double s_pi = 1.4;  // fourth-order "pi" moments
  double s_m = 1.98;  // third-order "m" moments
  // s_q = 0 or s_m = 0 selects the TRT magic rate for that moment (Lambda = (1/s_nu - 1/2)(1/s - 1/2)).
  // With both magic, bounce-back walls sit (almost) exactly half-way (Ginzburg & d'Humieres 2003),
  // but as tau -> 1/2 that rate tends to zero: at nu = 0.003 the 64^3 Taylor-Green test blew up at
  // step 1050 with magic odd rates and ran stably with d'Humieres' 1.2 and 1.98, hence the defaults.
};

struct CollisionConfig {
  CollisionKind kind = CollisionKind::TRT;
  double tau = 0.6;          // shear relaxation time; nu = (tau - 1/2)/3. Must exceed 0.5.
  double magic = 3.0 / 16.0; // Lambda of TRT (and of MRT's s_q when that is 0); 3/16 puts a
                             // bounce-back wall exactly half-way.
  MrtRates mrt{};
};

enum class FaceType { Periodic, Wall };

// One face of the box. A wall is half-way bounce-back (Ladd 1994) with the wall-velocity term
// -6 w_i rho_0 (c_i . u_w) for a moving wall; a periodic face wraps to the opposite face.
struct Face {
  FaceType type = FaceType::Periodic;
  std::array<double, 3> velocity{0.0, 0.0, 0.0};
};

// Faces in the order x-, x+, y-, y+, z-, z+.
enum FaceId { XMinus = 0, XPlus = 1, YMinus = 2, YPlus = 3, ZMinus = 4, ZPlus = 5 };

struct Boundaries {
  std::array<Face, 6> faces{};
  static Boundaries all_periodic() { return Boundaries{}; }
  static Boundaries all_walls() {
    Boundaries b;
    for (auto& f : b.faces)
      f.type = FaceType::Wall;
    return b;
  }
  bool periodic(int axis) const { return faces[2 * axis].type == FaceType::Periodic; }
};

// LatticeConfig::prefetch_bytes: the distance tuned at run time (prefetch_tuner.hpp), and the
// largest fixed one accepted (bytes).
inline constexpr int prefetch_auto = -1;
inline constexpr int max_prefetch_bytes = 65536;

struct LatticeConfig {
  std::array<int, 3> size{32, 32, 32};
  Boundaries boundaries{};
  CollisionConfig collision{};
  bool with_force = true;     // allocate a force-density field and apply it with Guo's scheme
  bool store_velocity = true; // each step writes the velocity of its collision to the velocity
                              // field (always allocated; compute_macroscopic fills it on demand)
  // Software prefetch distance of the step, bytes ahead in every population and force stream
  // (0: none, the hardware prefetchers alone; prefetch_auto: chosen by the lattice from its own
  // timed steps, per parity, among PrefetchTuner::candidates, prefetch_tuner.hpp). A step walks 19
  // population streams (and 3 force streams) at once, more than the hardware prefetchers follow;
  // `lbmix bench lbm` measures the gain (prefetch_speedup_*). The best distance is the machine's:
  // on the AMD EPYC kind with AVX-512 256 B (4 lines, one chunk of double cells ahead) was best of
  // 128 .. 1024 B once the collision lost its products by zero; on one without AVX-512, 128 B.
  int prefetch_bytes = prefetch_auto;
};

// Throws std::invalid_argument with a message that names the offending setting and the
// accepted range (tau <= 0.5, sizes < 1, a periodic face paired with a wall, rates outside (0,2)).
void validate(const LatticeConfig& cfg);

// Kinematic viscosity of a relaxation time and back (lattice units).
constexpr double viscosity_from_tau(double tau) {
  return (tau - 0.5) / 3.0;
}
constexpr double tau_from_viscosity(double nu) {
  return 3.0 * nu + 0.5;
}

} // namespace lbmix::lbm
