// Event-driven motion inside a step: exact event times, the e = 1, mu = 0 gas (energy to round-off,
// no overlap), momentum conservation, independence of the step split, dense resting beds.
#include "particles/equations_of_motion.hpp"
#include "particles/hard_sphere_events.hpp"
#include "particles/neighbour_search.hpp"
#include "particles/placement.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
using lbmix::particles::test::max_overlap;

lp::SphereSet random_gas(std::size_t n, double a, const lp::Box& box, std::uint64_t seed, bool spin = false) {
  lp::Random rng(seed);
  const std::vector<double> radii(n, a);
  const auto x = lp::random_sequential_addition(radii, box, box.lo, box.hi, rng);
  lp::SphereSet s;
  for (const auto& p : x) {
    const Vector3d v(rng.normal(), rng.normal(), rng.normal());
    const Vector3d w = spin ? Vector3d(rng.normal(), rng.normal(), rng.normal()) : Vector3d::Zero();
    s.add(p, a, 1.0, 0, v, w);
  }
  return s;
}

const lp::Box kBigBox = lp::Box::walls(Vector3d::Constant(-100.0), Vector3d::Constant(100.0));
} // namespace

TEST(HardSphereEvents, HeadOnPairCollidesAtTheExactTimeWithinTheStep) {
  // Spheres of radius 1 at x = -3 and x = +3 approach at 1 each: contact at t = 2 (gap 4, speed 2).
  // Equal masses, e = 1: velocities exchange; at t = 5 they are back at +-1 + (5 - 2) * 1 = +-4.
  lp::SphereSet s;
  s.add(Vector3d(-3, 0, 0), 1.0, 1.0, 0, Vector3d(1, 0, 0));
  s.add(Vector3d(3, 0, 0), 1.0, 1.0, 0, Vector3d(-1, 0, 0));
  lp::HardSphereEvents ev(kBigBox, lp::EventConfig{});
  const auto st = ev.advance_with_collisions(s, 5.0);
  EXPECT_EQ(st.sphere_events, 1u);
  // Positions are sums of a few exactly representable numbers; 1e-14 is round-off.
  EXPECT_NEAR(s.position[0].x(), -4.0, 1e-14);
  EXPECT_NEAR(s.position[1].x(), 4.0, 1e-14);
  EXPECT_NEAR(s.velocity[0].x(), -1.0, 1e-14);
  EXPECT_NEAR(s.velocity[1].x(), 1.0, 1e-14);
}

TEST(HardSphereEvents, WallBounceWithRestitution) {
  // Radius 0.5 at z = 2, falling at 3 onto the floor z = 0 with e = 0.5: contact at t = 0.5, then
  // rising at 1.5 for 0.5: z = 0.5 + 0.75 = 1.25.
  lp::SphereSet s;
  s.add(Vector3d(0, 0, 2.0), 0.5, 1.0, 0, Vector3d(0, 0, -3.0));
  const lp::Box box = lp::Box::walls(Vector3d(-5, -5, 0), Vector3d(5, 5, 10));
  lp::EventConfig cfg;
  cfg.model = {0.5, 0.0};
  lp::HardSphereEvents ev(box, cfg);
  const auto st = ev.advance_with_collisions(s, 1.0);
  EXPECT_EQ(st.wall_events, 1u);
  EXPECT_NEAR(s.position[0].z(), 1.25, 1e-14); // round-off of a few operations on O(1) numbers
  EXPECT_NEAR(s.velocity[0].z(), 1.5, 1e-14);
}

TEST(HardSphereEvents, ElasticFrictionlessGasConservesEnergyAndNeverOverlaps) {
  // 2000 spheres, packing fraction 0.3, walled in z and periodic in x and y (both boundary kinds).
  const std::size_t n = 2000;
  const double a = 1.0;
  const double side = std::cbrt(n * (4.0 / 3.0) * std::numbers::pi / 0.3);
  lp::Box box{Vector3d::Zero(), Vector3d::Constant(side), {true, true, false}};
  lp::SphereSet s = random_gas(n, a, box, 11);
  lp::EventConfig cfg;
  cfg.model = {1.0, 0.0};
  lp::HardSphereEvents ev(box, cfg);
  const double e0 = lp::kinetic_energy(s);
  const double dt = 0.05; // rms displacement 0.05 a per step: a missed collision would leave an overlap
  std::size_t collisions = 0, walls = 0;
  double worst = 0.0;
  int steps = 0;
  while (collisions < 100000 && steps < 5000) {
    const auto st = ev.advance_with_collisions(s, dt);
    collisions += st.sphere_events + st.wall_events;
    walls += st.wall_events;
    worst = std::max(worst, max_overlap(s, box));
    ++steps;
  }
  ASSERT_GE(collisions, 100000u);
  EXPECT_GT(walls, 1000u);
  // Each collision rounds the energy at ~1e-16 relative; 1e5 of them random-walk to ~1e-14.
  // The requirement (issue 4) is 1e-10.
  EXPECT_LT(std::abs(lp::kinetic_energy(s) - e0) / e0, 1e-10);
  // Contacts are reached exactly up to the round-off of positions ~ side * 1e-16 ~ 1e-14.
  EXPECT_LT(worst, 1e-10);
}

TEST(HardSphereEvents, LargeStepsWithRebuildsKeepEnergyAndNoOverlap) {
  // dt so large that spheres cross many radii per step: the skin is capped at one radius and exit
  // events rebuild the neighbour list inside the step.
  const std::size_t n = 500;
  const double side = std::cbrt(n * (4.0 / 3.0) * std::numbers::pi / 0.2);
  const lp::Box box = lp::Box::walls(Vector3d::Zero(), Vector3d::Constant(side));
  lp::SphereSet s = random_gas(n, 1.0, box, 5);
  lp::EventConfig cfg;
  cfg.model = {1.0, 0.0};
  lp::HardSphereEvents ev(box, cfg);
  const double e0 = lp::kinetic_energy(s);
  std::size_t rebuilds = 0, collisions = 0;
  for (int k = 0; k < 5; ++k) {
    const auto st = ev.advance_with_collisions(s, 4.0);
    rebuilds += st.rebuilds;
    collisions += st.sphere_events;
    // A missed contact at any instant would most likely leave spheres overlapping at the end.
    EXPECT_LT(max_overlap(s, box), 1e-10); // as in the gas test
  }
  EXPECT_GT(rebuilds, 10u);
  EXPECT_GT(collisions, 5000u);
  EXPECT_LT(std::abs(lp::kinetic_energy(s) - e0) / e0, 1e-12); // ~1e4 collisions of 1e-16 each
}

TEST(HardSphereEvents, ResultDoesNotDependOnTheStepSplit) {
  // Ballistic motion between events is exact, so one step of T and 50 steps of T/50 carry out the
  // same events; with inelastic, frictional collisions (e = 0.8, mu = 0.3) they must agree up to
  // round-off amplified by a few collisions per sphere.
  const lp::Box box{Vector3d::Zero(), Vector3d::Constant(12.0), {true, false, true}};
  const lp::SphereSet s0 = random_gas(60, 1.0, box, 3, true);
  lp::EventConfig cfg;
  cfg.model = {0.8, 0.3};
  cfg.elastic_window_over_dt = 0.0; // the TC window scales with dt; switched off to compare splits
  lp::SphereSet a = s0, b = s0;
  lp::HardSphereEvents ea(box, cfg), eb(box, cfg);
  const double T = 1.0;
  const auto st = ea.advance_with_collisions(a, T);
  std::size_t events_b = 0;
  for (int k = 0; k < 50; ++k) {
    const auto sb = eb.advance_with_collisions(b, T / 50);
    events_b += sb.sphere_events + sb.wall_events;
  }
  EXPECT_EQ(st.sphere_events + st.wall_events, events_b);
  EXPECT_GT(events_b, 30u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    Vector3d d = b.position[i] - a.position[i];
    for (int k = 0; k < 3; ++k) // the same point on either side of a periodic face
      if (box.periodic[k])
        d[k] -= box.length(k) * std::round(d[k] / box.length(k));
    // Round-off ~1e-15, grown by a factor ~(mean free path / a) per collision over ~2 collisions
    // per sphere: 1e-9 is far above that and far below any real difference (O(1)).
    EXPECT_LT(d.norm(), 1e-9);
    EXPECT_LT((b.velocity[i] - a.velocity[i]).norm(), 1e-9);
    EXPECT_LT((b.angular_velocity[i] - a.angular_velocity[i]).norm(), 1e-9);
  }
}

TEST(HardSphereEvents, SphereSphereEventsConserveLinearAndAngularMomentum) {
  // A free cluster with friction and e < 1, in a box far larger than its excursion (no wall events):
  // every event conserves linear momentum and angular momentum about the contact point, hence about
  // the origin, orbital plus spin.
  lp::SphereSet s;
  lp::Random rng(9);
  const lp::Box inner = lp::Box::walls(Vector3d::Constant(-6.0), Vector3d::Constant(6.0));
  const std::vector<double> radii{1.0, 0.7, 1.3, 0.9, 1.1, 0.8, 1.2, 1.0, 0.6, 1.4, 1.0, 0.9};
  const auto x = lp::random_sequential_addition(radii, inner, inner.lo, inner.hi, rng);
  for (std::size_t i = 0; i < x.size(); ++i) {
    // Velocities toward the centre so that the cluster collides a lot before dispersing.
    const Vector3d v = -0.5 * x[i] + 0.3 * Vector3d(rng.normal(), rng.normal(), rng.normal());
    s.add(x[i], radii[i], rng.uniform(1.0, 3.0), 0, v, Vector3d(rng.normal(), rng.normal(), rng.normal()));
  }
  lp::EventConfig cfg;
  cfg.model = {0.7, 0.25};
  lp::HardSphereEvents ev(kBigBox, cfg);
  const Vector3d P0 = lp::linear_momentum(s), L0 = lp::angular_momentum(s);
  const double E0 = lp::kinetic_energy(s);
  std::size_t events = 0, sticking = 0;
  for (int k = 0; k < 40; ++k) {
    const auto st = ev.advance_with_collisions(s, 0.25);
    ASSERT_EQ(st.wall_events, 0u);
    events += st.sphere_events;
    sticking += st.sticking_events;
  }
  EXPECT_GT(events, 10u);
  EXPECT_GT(sticking, 0u);
  EXPECT_LT(lp::kinetic_energy(s), E0); // inelastic and frictional
  // Momenta are O(10); each event rounds at ~1e-15 relative: 1e-12 absolute is round-off.
  EXPECT_LT((lp::linear_momentum(s) - P0).norm(), 1e-12);
  EXPECT_LT((lp::angular_momentum(s) - L0).norm(), 1e-11); // |x| ~ 10 multiplies the rounding
}

TEST(HardSphereEvents, ImmobileSphereIsAnObstacle) {
  lp::SphereSet s;
  s.add(Vector3d(0, 0, 0), 1.0, 1.0, 0, Vector3d::Zero(), Vector3d::Zero(), false);
  s.add(Vector3d(0, 0, 4), 1.0, 1.0, 0, Vector3d(0, 0, -1));
  lp::HardSphereEvents ev(kBigBox, lp::EventConfig{});
  const auto st = ev.advance_with_collisions(s, 4.0); // contact at t = 2, back at z = 4 at t = 4
  EXPECT_EQ(st.sphere_events, 1u);
  EXPECT_EQ(s.position[0], Vector3d::Zero());
  EXPECT_NEAR(s.position[1].z(), 4.0, 1e-14); // round-off
  EXPECT_NEAR(s.velocity[1].z(), 1.0, 1e-14);
}

TEST(HardSphereEvents, InelasticColumnOnTheFloorStaysRobust) {
  // A column of touching spheres resting on the floor under gravity with e = 0.3: the zero-time
  // collision cascade of each step would not end without the TC window (hard_sphere_events.hpp).
  lp::SphereSet s;
  const double a = 1.0;
  for (int k = 0; k < 8; ++k)
    s.add(Vector3d(0, 0, a + 2.0 * a * k), a, 2.5);
  const lp::Box box = lp::Box::walls(Vector3d(-3, -3, 0), Vector3d(3, 3, 40));
  lp::EventConfig cfg;
  cfg.model = {0.3, 0.1};
  lp::HardSphereEvents ev(box, cfg);
  const double dt = 0.05;
  std::size_t max_events = 0;
  for (int step = 0; step < 400; ++step) {
    lp::apply_acceleration(s, dt, Vector3d(0, 0, -1.0));
    const auto st = ev.advance_with_collisions(s, dt);
    max_events = std::max(max_events, st.sphere_events + st.wall_events);
    ASSERT_LT(max_overlap(s, box), 1e-10); // as in the gas test
  }
  // An elastic cascade of 8 in a column takes ~k^2/2 events; far fewer than the event budget.
  EXPECT_LT(max_events, 200u);
  // The column stays a column resting on the floor: the top within a small fraction of a of 15 a.
  EXPECT_NEAR(s.position[7].z(), 15.0 * a, 0.1 * a);
}

TEST(HardSphereEvents, RejectsBadInput) {
  lp::EventConfig cfg;
  cfg.model.restitution = 1.5;
  EXPECT_THROW(lp::HardSphereEvents(kBigBox, cfg), std::invalid_argument);
  lp::HardSphereEvents ev(kBigBox, lp::EventConfig{});
  lp::SphereSet s;
  s.add(Vector3d::Zero(), 1.0, 1.0);
  EXPECT_THROW(ev.advance_with_collisions(s, -1.0), std::invalid_argument);
}
