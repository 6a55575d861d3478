#include "lbm/lattice.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <omp.h>

using namespace lbmix::lbm;

// A closed box (all faces walls, one moving tangentially: a lid-driven cavity) with a body force:
// half-way bounce-back conserves mass exactly, so 1000 steps keep it to round-off. 1e-12
// relative is the bound; double round-off over 1000 steps of ~1e4 cells is ~1e-14.
TEST(Conservation, MassInClosedBoxWithMovingLidAndForce) {
  for (auto kind : {CollisionKind::BGK, CollisionKind::TRT, CollisionKind::MRT}) {
    LatticeConfig cfg;
    cfg.size = {20, 18, 16};
    cfg.boundaries = Boundaries::all_walls();
    cfg.boundaries.faces[ZPlus].velocity = {0.05, 0.02, 0.0};
    cfg.collision.kind = kind;
    cfg.collision.tau = 0.56;
    Lattice<double> lat(cfg);
    lat.fill_force({1e-5, -2e-5, 3e-5});
    lat.initialise([](int, int, int) { return Macroscopic<double>{1.0, {0.0, 0.0, 0.0}}; });
    const double m0 = lat.total_mass();
    for (int s = 0; s < 1000; ++s)
      lat.step();
    const double m1 = lat.total_mass();
    std::printf("closed box %s: relative mass change %.3e after 1000 steps\n",
                std::string(to_string(kind)).c_str(), std::abs(m1 - m0) / m0);
    EXPECT_LT(std::abs(m1 - m0) / m0, 1e-12) << to_string(kind);
    EXPECT_TRUE(std::isfinite(lat.kinetic_energy()));
  }
}

// A periodic box gains exactly F per cell and step of momentum (Guo forcing is exact for the
// first moment). 1e-12 relative: round-off.
TEST(Conservation, MomentumGainEqualsForceInPeriodicBox) {
  LatticeConfig cfg;
  cfg.size = {8, 6, 5};
  cfg.collision.tau = 0.8;
  Lattice<double> lat(cfg);
  lat.fill_force({1e-4, 0.0, -2e-4});
  lat.initialise([](int, int, int) { return Macroscopic<double>{1.0, {0.0, 0.0, 0.0}}; });
  const int steps = 50;
  for (int s = 0; s < steps; ++s)
    lat.step();
  double jx = 0, jz = 0;
  for (std::size_t c = 0; c < lat.cells(); ++c) {
    const auto m = lat.macroscopic(c);
    jx += m.rho * m.u[0];
    jz += m.rho * m.u[2];
  }
  // The fluid starts at rest (populations carry -F/2, u = 0), so after `steps` steps the
  // momentum, u including F/2, is steps * F per cell.
  const double cells = double(lat.cells());
  EXPECT_NEAR(jx / (cells * steps * 1e-4), 1.0, 1e-12);
  EXPECT_NEAR(jz / (cells * steps * -2e-4), 1.0, 1e-12);
}

// The same steps with 1 and 2 threads give bitwise the same populations (each cell's update is
// independent of the schedule). 36 000 cells: above the size below which a step runs serially.
TEST(Conservation, ThreadCountDoesNotChangeResult) {
  LatticeConfig cfg;
  cfg.size = {40, 30, 30};
  cfg.boundaries.faces[YMinus].type = cfg.boundaries.faces[YPlus].type = FaceType::Wall;
  cfg.boundaries.faces[YPlus].velocity = {0.03, 0.0, 0.0};
  cfg.collision.kind = CollisionKind::MRT;
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Lattice<double> lat(cfg);
    lat.fill_force({1e-5, 0.0, 0.0});
    lat.initialise([](int x, int, int z) {
      return Macroscopic<double>{1.0, {0.01 * std::sin(x), 0.0, 0.01 * z}};
    });
    for (int s = 0; s < 21; ++s)
      lat.step();
    std::vector<double> all;
    for (std::size_t c = 0; c < lat.cells(); ++c) {
      double f[d3q19::Q];
      lat.populations(c, f);
      all.insert(all.end(), f, f + d3q19::Q);
    }
    return all;
  };
  const auto one = run(1), two = run(2);
  omp_set_num_threads(2);
  EXPECT_EQ(one, two);
}
