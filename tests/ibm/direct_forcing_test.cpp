// Multi-direct forcing on a sphere moving through a quiescent grid.
#include "ibm/direct_forcing.hpp"
#include "ibm/rigid_bodies.hpp"
#include "ibm/sphere_surface.hpp"
#include "ibm/transfer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace lbmix::ibm {
namespace {

struct Case {
  RigidBodies bodies;
  MarkerSet m;
  SpreadPlan plan;
};

template <class Real>
Case moving_sphere(const Grid<Real>& grid, Kernel k) {
  Case c;
  // Radius 6 (the base case), translating and spinning: |U| up to 0.01 + 6·0.002 = 0.022.
  c.bodies.add_body(c.bodies.add_template(sphere_markers(6.0, 0.7)), {15.3, 16.1, 14.7},
                    {0.01, -0.004, 0.002}, {0.0, 0.0, 0.002});
  pose_markers(c.bodies, c.m);
  c.plan.build(grid.n, grid.periodic, grid.spacing, k, c.m);
  return c;
}

TEST(DirectForcing, NoSlipErrorFallsWithIterations) {
  for (Kernel k : {Kernel::Roma3, Kernel::Peskin4, Kernel::Linear2}) {
    Grid<double> grid({32, 32, 32}, {true, true, true}, 1.0);
    Case c = moving_sphere(grid, k);
    ForcingConfig cfg;
    cfg.response = 0.5; // lattice Boltzmann, Guo forcing, ρ = 1
    cfg.max_iterations = 8;
    const ForcingReport r = direct_forcing(grid.view(), c.plan, c.m, cfg);
    ASSERT_EQ(r.iterations, 8);
    ASSERT_EQ(r.history.size(), 9u);
    // Quiescent fluid: the first error is the surface speed itself.
    double speed = 0;
    for (std::size_t l = 0; l < c.m.size(); ++l)
      speed = std::max(speed, std::hypot(c.m.u_target[0][l], c.m.u_target[1][l], c.m.u_target[2][l]));
    EXPECT_NEAR(r.history[0].max, speed, 1e-15);
    std::printf("%s:", std::string(kernel_name(k)).c_str());
    for (const NoSlipError& e : r.history)
      std::printf(" %.2e/%.2e", e.max, e.rms);
    std::printf("  (max/rms per sweep)\n");
    for (std::size_t i = 1; i < r.history.size(); ++i) {
      EXPECT_LT(r.history[i].rms, r.history[i - 1].rms) << kernel_name(k) << " sweep " << i;
      EXPECT_LT(r.history[i].max, r.history[i - 1].max) << kernel_name(k) << " sweep " << i;
    }
    // The sweeps form a relaxation that removes most of the slip: after 8 sweeps the rms error is
    // below a tenth of the surface speed for every kernel (a diverging or stalled scheme is not).
    EXPECT_LT(r.final_error.rms, 0.1 * speed) << kernel_name(k);
  }
}

TEST(DirectForcing, VelocityCorrectionIsResponseTimesSpreadForce) {
  // Starting from rest, u = response · f on the grid after any number of sweeps (both are sums of
  // the same spread increments), and the grid momentum Σ h³ u equals response · Σ F ΔV.
  Grid<double> grid({28, 30, 26}, {true, false, true}, 1.0);
  Case c = moving_sphere(grid, Kernel::Roma3);
  ForcingConfig cfg;
  cfg.response = 0.25;
  cfg.max_iterations = 3;
  direct_forcing(grid.view(), c.plan, c.m, cfg);
  double worst = 0;
  for (int d = 0; d < 3; ++d)
    for (std::size_t i = 0; i < grid.size(); ++i)
      worst = std::max(worst, std::fabs(grid.u[d][i] - cfg.response * grid.force[d][i]));
  // Node values of order 0.02, each a sum of a few hundred increments: round-off below 1e-16·100.
  EXPECT_LT(worst, 1e-15);
  BodyLoads loads;
  body_loads(c.bodies, c.m, 1.0, loads);
  for (int d = 0; d < 3; ++d) {
    double momentum = 0;
    for (double u : grid.u[d])
      momentum += u;
    // Sum of ~25000 nodes of order 0.02: round-off ~1e-13.
    EXPECT_NEAR(momentum, -cfg.response * loads.force[d][0], 1e-12) << d;
  }
  // Dragging a sphere through fluid at rest: the fluid holds it back.
  EXPECT_LT(loads.force[0][0], 0.0);
  EXPECT_GT(loads.force[1][0], 0.0);
  EXPECT_LT(loads.torque[2][0], 0.0);
}

TEST(DirectForcing, StopsAtTheTolerance) {
  Grid<float> grid({32, 32, 32}, {true, true, true}, 1.0);
  Case c = moving_sphere(grid, Kernel::Roma3);
  ForcingConfig cfg;
  cfg.max_iterations = 50;
  cfg.tolerance = 5e-3; // a quarter of the initial error of 0.022, reached within a few sweeps
  const ForcingReport r = direct_forcing(grid.view(), c.plan, c.m, cfg);
  EXPECT_GT(r.iterations, 0);
  EXPECT_LT(r.iterations, 50);
  EXPECT_LT(r.final_error.max, cfg.tolerance);
  for (std::size_t i = 0; i + 1 < r.history.size(); ++i)
    EXPECT_GE(r.history[i].max, cfg.tolerance);
}

TEST(DirectForcing, ZeroIterationsOnlyMeasures) {
  Grid<double> grid({24, 24, 24}, {true, true, true}, 1.0);
  Case c = moving_sphere(grid, Kernel::Peskin4);
  ForcingConfig cfg;
  cfg.max_iterations = 0;
  const ForcingReport r = direct_forcing(grid.view(), c.plan, c.m, cfg);
  EXPECT_EQ(r.iterations, 0);
  ASSERT_EQ(r.history.size(), 1u);
  for (int d = 0; d < 3; ++d)
    for (double f : grid.force[d])
      ASSERT_EQ(f, 0.0);
  cfg.response = 0.0;
  EXPECT_THROW(direct_forcing(grid.view(), c.plan, c.m, cfg), std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
