#pragma once
// The paper's initial state: N spheres (one or more kinds by radius/density, mixed at random)
// poured into the box and settled under gravity (-z) with the collision code into a random packing
// on the floor (box.lo.z). The base case is 3600 spheres of radius 6 on a 360 × 360 floor, about
// four layers or 8a thick.
//
// Procedure (deterministic for a seed):
// 1. Kinds are assigned by their fractions (rounded counts) and shuffled, so kinds are mixed.
// 2. Random sequential addition (placement.hpp) in a layer above the floor of thickness
//    V_solid / (A_floor * initial_packing_fraction), spheres at rest.
// 3. Settling, in an internal time unit in which g = 1 (only the final positions matter):
//    per step  v += g dt;  advance_with_collisions(dt) (restitution e, friction mu of `model`);
//    v *= (1 - damping), omega *= (1 - damping). The damping stands in for the fluid's drag and
//    the e < 1 for dry dissipation, so the bed comes to rest; the TC window of the event code keeps
//    the resting contacts from collapsing inelastically (hard_sphere_events.hpp).
//    dt = dt_over_time_scale * sqrt(a_max / g). The bed is settled when the mean sphere height
//    changes by less than rest_height_change_over_radius * a_min over rest_window steps. (A hard-
//    sphere bed under impulsive gravity never comes fully to rest: every step the weight is carried
//    by a cascade of collisions that taps the bed and keeps compacting it slowly toward random close
//    packing, so "settled" means its mean height has stopped changing on the scale of a.)
// 4. Velocities are set to zero.
// Bed height: the mean, over square floor bins of side ~2 a_max, of the highest sphere top
// (z + a) above the floor in each bin, i.e. the mean height of the bed's upper surface.
// Packing fraction: V_solid / (A_floor * bed_height). Also reported: the packing fraction of the
// bed's interior (the exact solid volume between 2 a_max and bed_height - 2 a_max above the floor,
// over that slab's volume), which measures the packing itself without its rough top and the
// ordered layer at the floor.
#include "particles/box.hpp"
#include "particles/collision_model.hpp"
#include "particles/sphere_set.hpp"

#include <cstdint>
#include <ostream>
#include <vector>

namespace lbmix::particles {

struct SphereKind {
  double radius = 6.0;
  double density = 2.5;
  double fraction = 1.0; // share of the number of spheres (normalised over the kinds)
  int type = 0;          // type tag given to these spheres
};

struct BedConfig {
  Box box =
      Box{Eigen::Vector3d(-0.5, -0.5, -0.5), Eigen::Vector3d(359.5, 359.5, 299.5), {false, false, false}};
  std::size_t spheres = 3600;
  std::vector<SphereKind> kinds{SphereKind{}};
  double initial_packing_fraction = 0.2; // of the poured layer (RSA jams near 0.38)
  CollisionModel model{0.5, 0.1};        // settling collisions (the paper's mu = 0.1)
  double damping = 0.05;                 // velocity reduction per step
  double dt_over_time_scale = 0.2;       // dt / sqrt(a_max / g)
  int max_steps = 2000;
  int rest_window = 20;
  double rest_height_change_over_radius = 0.02;
  std::uint64_t seed = 1;
  std::ostream* log = nullptr; // progress lines, if given
};

struct BedResult {
  SphereSet spheres;
  double bed_height = 0.0;       // mean upper-surface height above the floor
  double packing_fraction = 0.0; // V_solid / (A_floor bed_height)
  double interior_packing_fraction = 0.0;
  double max_top = 0.0;       // highest sphere top above the floor
  int steps = 0;              // settling steps taken
  bool settled = false;       // rest criterion met before max_steps
  std::size_t collisions = 0; // sphere-sphere + sphere-wall events while settling
};

// Throws std::invalid_argument for a bad configuration (no kinds, non-positive sizes, z periodic,
// poured layer higher than the box).
BedResult generate_bed(const BedConfig& cfg);

// The height and packing measures above, for any set resting on the floor of `box`.
struct BedMeasures {
  double bed_height = 0.0;
  double packing_fraction = 0.0;
  double interior_packing_fraction = 0.0;
  double max_top = 0.0;
};
BedMeasures measure_bed(const SphereSet& s, const Box& box);

} // namespace lbmix::particles
