// The whole immersed-boundary step gives the same bits with 1, 2 and 3 OpenMP threads: grid force
// and velocity, marker forces, no-slip errors, and per-body force and torque.
#include "ibm/direct_forcing.hpp"
#include "ibm/rigid_bodies.hpp"
#include "ibm/sphere_surface.hpp"
#include "ibm/transfer.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>
#include <span>
#include <vector>

namespace lbmix::ibm {
namespace {

template <class Real>
struct Outcome {
  std::array<std::vector<Real>, 3> u, f;
  std::array<std::vector<double>, 3> marker_force;
  BodyLoads loads;
  std::vector<double> errors;
};

template <class Real>
Outcome<Real> run(int threads, std::array<bool, 3> periodic, Kernel k, std::size_t spheres) {
  omp_set_num_threads(threads);
  const std::array<int, 3> n{48, 40, 44};
  Grid<Real> grid(n, periodic, 1.0);
  test::Random rng(2024);
  test::fill_random(grid, rng, 0.01);
  RigidBodies bodies;
  const auto tid = bodies.add_template(sphere_markers(6.0, 0.7));
  // A cluster of spheres in contact (supports overlap), one straddling the x and y faces (or
  // touching the walls there), and one close to the z = 0 face.
  const Vec3 centres[] = {{20.0, 20.0, 20.0}, {32.0, 20.0, 20.0}, {26.0, 30.4, 20.0},
                          {26.0, 25.0, 29.9}, {6.2, 6.1, 30.0},   {30.0, 12.0, 6.3}};
  for (const Vec3& c : std::span(centres).first(spheres))
    bodies.add_body(tid, c, {rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01)},
                    {rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3), rng.uniform(-1e-3, 1e-3)},
                    rotation_about_axis({0.6, 0.0, 0.8}, rng.uniform(0.0, 6.0)));
  if (periodic[0] && spheres > 4)
    bodies.centre[0][4] = 1.0; // across the x and y periodic faces
  if (periodic[1] && spheres > 4)
    bodies.centre[1][4] = -2.0;
  MarkerSet m;
  pose_markers(bodies, m);
  // Enough markers that the transfers really run in parallel; with all six spheres the other
  // loops too (they go serial below their thresholds).
  EXPECT_GT(static_cast<std::ptrdiff_t>(m.size()), parallel_min_transfer_markers);
  if (spheres == std::size(centres)) {
    EXPECT_GT(static_cast<std::ptrdiff_t>(m.size()), parallel_min_markers);
  } else {
    EXPECT_LE(static_cast<std::ptrdiff_t>(m.size()), parallel_min_markers);
  }
  SpreadPlan plan;
  plan.build(n, periodic, 1.0, k, m, 8);
  ForcingConfig cfg;
  cfg.max_iterations = 3;
  const ForcingReport r = direct_forcing(grid.view(), plan, m, cfg);
  Outcome<Real> out;
  out.u = grid.u;
  out.f = grid.force;
  out.marker_force = m.force;
  body_loads(bodies, m, 1.0, out.loads);
  for (const NoSlipError& e : r.history) {
    out.errors.push_back(e.max);
    out.errors.push_back(e.rms);
  }
  return out;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

template <class Real>
void expect_same(const Outcome<Real>& a, const Outcome<Real>& b, const char* what) {
  for (int d = 0; d < 3; ++d) {
    EXPECT_TRUE(same_bits(a.u[d], b.u[d])) << what << " grid velocity " << d;
    EXPECT_TRUE(same_bits(a.f[d], b.f[d])) << what << " grid force " << d;
    EXPECT_TRUE(same_bits(a.marker_force[d], b.marker_force[d])) << what << " marker force " << d;
    EXPECT_TRUE(same_bits(a.loads.force[d], b.loads.force[d])) << what << " body force " << d;
    EXPECT_TRUE(same_bits(a.loads.torque[d], b.loads.torque[d])) << what << " body torque " << d;
  }
  EXPECT_TRUE(same_bits(a.errors, b.errors)) << what << " no-slip errors";
}

template <class Real>
void check(std::array<bool, 3> periodic, Kernel k, const char* what, std::size_t spheres = 6) {
  const int saved = omp_get_max_threads();
  const Outcome<Real> one = run<Real>(1, periodic, k, spheres);
  const Outcome<Real> two = run<Real>(2, periodic, k, spheres);
  const Outcome<Real> three = run<Real>(3, periodic, k, spheres);
  omp_set_num_threads(saved);
  expect_same(one, two, what);
  expect_same(one, three, what);
  // Guard against comparing a run with itself: the forcing changed the field.
  double moved = 0;
  for (double v : one.loads.force[0])
    moved += std::fabs(v);
  EXPECT_GT(moved, 0.0);
}

TEST(Determinism, PeriodicFloatRoma) {
  check<float>({true, true, true}, Kernel::Roma3, "periodic float roma3");
}
TEST(Determinism, WallsDoublePeskin) {
  check<double>({false, false, true}, Kernel::Peskin4, "walls double peskin4");
}
TEST(Determinism, MixedFloatLinear) {
  check<float>({true, false, false}, Kernel::Linear2, "mixed float linear2");
}
// Two spheres in contact (1 580 markers): parallel transfers, the other loops on one thread.
TEST(Determinism, TwoSpheresParallelTransfersOnly) {
  check<double>({true, true, true}, Kernel::Roma3, "two spheres roma3", 2);
}

} // namespace
} // namespace lbmix::ibm
