// Multi-direct forcing of one body on a dense block (block_forcing.hpp) against the global
// direct_forcing on the whole grid: the same algorithm, so the same result up to the order in which
// the spreading adds up contributions at a node (round-off): a sphere that crosses periodic faces,
// one against a wall, and one in a box so small that its block spans a whole periodic axis; and the
// block's stencil weights against axis_stencil's.
#include "ibm/block_forcing.hpp"
#include "ibm/rigid_bodies.hpp"
#include "ibm/sphere_surface.hpp"
#include "ibm/transfer.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace lbmix::ibm {
namespace {

struct Setup {
  std::array<int, 3> n;
  std::array<bool, 3> periodic;
  Vec3 centre;
  double radius;
};

// The support box of a sphere: the sphere, the kernel's half width and one node (as the coupling
// marks it), clamped to walls, the whole axis where it would wrap onto itself (support_box).
void support_block(const std::array<int, 3>& n, const std::array<bool, 3>& periodic, const Vec3& centre,
                   double radius, Kernel k, GridBlock& block) {
  block.reshape(
      support_box(n, periodic, {centre[0], centre[1], centre[2]}, radius + kernel_half_width(k) + 1.0));
}

void compare(const Setup& su, Kernel k, double response = 1.0) {
  Grid<double> global(su.n, su.periodic, 1.0), blocked(su.n, su.periodic, 1.0);
  // A non-uniform starting field (and force), the same in both grids.
  for (std::size_t i = 0; i < global.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double v = 0.01 * std::sin(0.37 * double(i) + a), f = 1e-5 * std::cos(0.11 * double(i) + a);
      global.u[a][i] = blocked.u[a][i] = v;
      global.force[a][i] = blocked.force[a][i] = f;
    }
  RigidBodies bodies;
  bodies.add_body(bodies.add_template(sphere_markers(su.radius, 0.7)), su.centre, {0.01, -0.004, 0.002},
                  {0.0, 0.001, 0.002});
  MarkerSet mg, mb;
  pose_markers(bodies, mg);
  pose_markers(bodies, mb);
  SpreadPlan plan;
  plan.build(su.n, su.periodic, 1.0, k, mg);
  ForcingConfig cfg;
  cfg.response = response;
  cfg.max_iterations = 3;
  const auto rg = direct_forcing(global.view(), plan, mg, cfg);

  GridBlock block;
  support_block(su.n, su.periodic, su.centre, su.radius, k, block);
  block.gather(blocked.view());
  BlockForcingScratch scratch;
  const auto rb = block_direct_forcing(su.n, su.periodic, 1.0, k, block, mb, 0, mb.size(), cfg, scratch);
  block.scatter(blocked.view());

  EXPECT_EQ(rb.iterations, rg.iterations);
  EXPECT_NEAR(rb.max_error, rg.final_error.max, 1e-14);
  EXPECT_NEAR(std::sqrt(rb.sum_sq_error / double(mb.size())), rg.final_error.rms, 1e-14);
  double fmax = 0, dmax = 0, umax = 0, dumax = 0;
  for (std::size_t i = 0; i < global.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      fmax = std::max(fmax, std::abs(global.force[a][i]));
      dmax = std::max(dmax, std::abs(global.force[a][i] - blocked.force[a][i]));
      umax = std::max(umax, std::abs(global.u[a][i]));
      dumax = std::max(dumax, std::abs(global.u[a][i] - blocked.u[a][i]));
    }
  EXPECT_LT(dmax, 1e-13 * fmax) << kernel_name(k);
  EXPECT_LT(dumax, 1e-13 * umax) << kernel_name(k);
  for (std::size_t l = 0; l < mg.size(); ++l)
    for (int a = 0; a < 3; ++a)
      ASSERT_NEAR(mb.force[a][l], mg.force[a][l], 1e-12 * (1.0 + std::abs(mg.force[a][l]))) << l;
}

TEST(BlockForcing, EqualsTheGlobalForcingAcrossPeriodicFaces) {
  for (Kernel k : {Kernel::Roma3, Kernel::Peskin4})
    compare({{32, 28, 30}, {true, true, true}, {1.3, 26.8, 15.1}, 6.0}, k);
}

// A response other than 1 (the block's force is the velocity change over the response).
TEST(BlockForcing, EqualsTheGlobalForcingWithAnotherResponse) {
  compare({{32, 28, 30}, {true, true, true}, {11.3, 13.8, 15.1}, 6.0}, Kernel::Roma3, 0.5);
  compare({{30, 30, 30}, {true, true, false}, {15.2, 14.6, 6.6}, 6.0}, Kernel::Peskin4, 2.0);
}

TEST(BlockForcing, EqualsTheGlobalForcingAtAWall) {
  compare({{30, 30, 30}, {true, true, false}, {15.2, 14.6, 6.6}, 6.0},
          Kernel::Roma3); // 0.1 above the floor plane
}

// Walls along x cut the stencils of the rows (their nodes beyond the wall have weight 0): at the
// low and the high x wall, and in a corner of three walls (the block's last row).
TEST(BlockForcing, EqualsTheGlobalForcingAtXWallsAndInACorner) {
  for (Kernel k : {Kernel::Roma3, Kernel::Peskin4, Kernel::Linear2}) {
    compare({{30, 30, 30}, {false, true, true}, {6.2, 14.6, 15.1}, 6.0}, k);
    compare({{30, 30, 30}, {false, true, true}, {22.8, 14.6, 15.1}, 6.0}, k);
    compare({{30, 30, 30}, {false, false, false}, {22.8, 22.9, 22.7}, 6.0}, k);
    compare({{30, 30, 30}, {false, false, false}, {6.1, 6.3, 6.2}, 6.0}, k);
  }
}

// Markers beyond a wall (an input radius larger than the hydrodynamic one lets a sphere's markers
// cross it): those whose stencil lies wholly beyond it force the wall's node with weight 1
// (axis_stencil), in the block as on the grid; the sphere's centre 2.5 cells from the walls, its
// markers up to 3.5 cells beyond them, in x (the stencils' rows) and z.
TEST(BlockForcing, EqualsTheGlobalForcingWithMarkersBeyondAWall) {
  for (Kernel k : {Kernel::Roma3, Kernel::Peskin4, Kernel::Linear2, Kernel::Cosine4}) {
    compare({{30, 30, 30}, {true, true, false}, {15.2, 14.6, 2.5}, 6.0}, k);
    compare({{30, 30, 30}, {false, true, true}, {27.0, 14.6, 15.1}, 6.0}, k);
    compare({{30, 30, 30}, {false, false, false}, {2.4, 14.6, 26.6}, 6.0}, k);
  }
}

TEST(BlockForcing, EqualsTheGlobalForcingWhenTheBlockSpansAPeriodicAxis) {
  compare({{14, 30, 30}, {true, true, true}, {3.1, 14.2, 15.5}, 4.5}, Kernel::Roma3);
}

// The block's stencil weights (computed for all markers in one vector loop, axis_stencil only where
// a wall drops a node) are axis_stencil's to the bit: markers across the periodic faces (negative
// unwrapped coordinates, where the floor must round down), against walls, and inside.
TEST(BlockForcing, StencilWeightsAreThoseOfAxisStencilToTheBit) {
  const std::array<int, 3> n{30, 28, 26};
  const std::array<bool, 3> periodic{true, true, false};
  for (Kernel k : {Kernel::Roma3, Kernel::Peskin4, Kernel::Linear2, Kernel::Cosine4}) {
    RigidBodies bodies;
    const auto t = bodies.add_template(sphere_markers(5.0, 0.7));
    bodies.add_body(t, {1.3, 26.9, 6.1});   // across two periodic faces, 0.1 above the floor plane
    bodies.add_body(t, {15.0, 14.0, 19.4}); // touching the top wall's kernel reach
    bodies.add_body(t, {-3.0, 9.5, 12.0});  // node-aligned centre, unwrapped below zero on x
    MarkerSet m;
    pose_markers(bodies, m);
    Grid<double> g(n, periodic, 1.0);
    ForcingConfig cfg;
    cfg.max_iterations = 0;
    cfg.measure_final_error = false;
    const int w = kernel_width(k);
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      GridBlock block;
      support_block(n, periodic, {bodies.centre[0][b], bodies.centre[1][b], bodies.centre[2][b]}, 5.0, k,
                    block);
      block.gather(g.view());
      BlockForcingScratch s;
      const std::size_t m0 = bodies.marker_begin[b], m1 = m0 + bodies.marker_count(b);
      block_direct_forcing(n, periodic, 1.0, k, block, m, m0, m1, cfg, s);
      // The weights the rows were built from: the vector loop's (s.wv, weight q of marker l at
      // (axis w + q) count + l) for the markers the rows take at once, the general construction's
      // (s.w) for the others (s.general: all of them for a kernel without vector weights).
      const std::size_t count = m1 - m0;
      std::vector<char> general(count, 0);
      for (const std::uint32_t l : s.general)
        general[l] = 1;
      for (std::size_t l = m0; l < m1; ++l)
        for (int a = 0; a < 3; ++a) {
          const AxisStencil st = make_axis_stencil(k, m.position[a][l], n[a], periodic[a]);
          for (int q = 0; q < w; ++q) {
            const std::size_t j = l - m0;
            const double got = general[j]
                                   ? s.w[(j * 3 + std::size_t(a)) * std::size_t(w) + std::size_t(q)]
                                   : s.wv[(std::size_t(a) * std::size_t(w) + std::size_t(q)) * count + j];
            ASSERT_EQ(got, st.w[q]) << kernel_name(k) << " body " << b << " marker " << l << " axis " << a
                                    << " entry " << q << (general[j] ? " (general)" : " (vector loop)");
          }
        }
    }
  }
}

// The gather and scatter over runs (the coupling's, a body's support inside its box) equal the
// whole box's on the cells of the runs and leave the others alone: a box across a periodic face,
// rows split where they wrap, every other cell of a row left out; the scatter adds the velocity
// change over the response to the force (response 1/2).
TEST(BlockForcing, GatherAndScatterOverRunsEqualTheWholeBoxOnTheirCells) {
  const std::array<int, 3> n{20, 18, 16};
  Grid<double> a(n, {true, true, true}, 1.0), b(n, {true, true, true}, 1.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int d = 0; d < 3; ++d) {
      a.u[d][i] = b.u[d][i] = 0.01 * std::sin(0.3 * double(i) + d);
      a.force[d][i] = b.force[d][i] = 1e-5 * std::cos(0.7 * double(i) + d);
    }
  const std::array<int, 3> lo{-3, 2, 5}, len{10, 9, 8};
  GridBlock whole, part;
  whole.reshape(lo, len);
  part.reshape(lo, len);
  // Runs: per block row the cells of even block x, each a run of one cell or, for the row's odd
  // y, the whole row split at the periodic face (contiguous in the grid on either side).
  std::vector<BlockRun> runs;
  std::vector<std::uint8_t> in_run(whole.size(), 0);
  for (int z = 0; z < len[2]; ++z)
    for (int y = 0; y < len[1]; ++y) {
      const std::uint32_t row = std::uint32_t((z * len[1] + y) * len[0]);
      const std::size_t grid_row = a.view().index(0, (lo[1] + y) % n[1], (lo[2] + z) % n[2]);
      auto gx = [&](int x) { return ((lo[0] + x) % n[0] + n[0]) % n[0]; };
      if (y % 2 == 1) {
        const int split = -lo[0]; // block x of grid x = 0
        runs.push_back({grid_row + std::size_t(gx(0)), row, std::uint32_t(split)});
        runs.push_back({grid_row, row + std::uint32_t(split), std::uint32_t(len[0] - split)});
        for (int x = 0; x < len[0]; ++x)
          in_run[row + std::uint32_t(x)] = 1;
      } else {
        for (int x = 0; x < len[0]; x += 2) {
          runs.push_back({grid_row + std::size_t(gx(x)), row + std::uint32_t(x), 1});
          in_run[row + std::uint32_t(x)] = 1;
        }
      }
    }
  whole.gather(a.view());
  part.gather(b.view(), runs.data(), runs.size());
  for (std::size_t k = 0; k < whole.size(); ++k)
    if (in_run[k]) {
      for (int d = 0; d < 3; ++d)
        ASSERT_EQ(part.u[4 * k + std::size_t(d)], whole.u[4 * k + std::size_t(d)]) << "block node " << k;
    }
  // A velocity change, as a forcing would make it, in both blocks (only on the runs' cells in the
  // whole one too, so that the two scatters agree there and leave the rest as it was).
  for (std::size_t k = 0; k < whole.size(); ++k)
    for (int d = 0; d < 3; ++d) {
      const double du = in_run[k] ? 1e-3 * std::cos(double(k) + d) : 0.0;
      whole.u[4 * k + std::size_t(d)] += du;
      part.u[4 * k + std::size_t(d)] = whole.u[4 * k + std::size_t(d)];
    }
  // A response whose inverse is not a power of two: (u_new - u_old)/response then rounds, so the
  // runs' four-cell scatter and the whole box's scalar loop agree only with the same arithmetic
  // (one fused multiply-add on an FMA machine).
  whole.response = part.response = 0.3;
  const Grid<double> before = b;
  whole.scatter(a.view());
  part.scatter(b.view(), runs.data(), runs.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int d = 0; d < 3; ++d) {
      ASSERT_EQ(b.u[d][i], a.u[d][i]) << "cell " << i;
      ASSERT_EQ(b.force[d][i], a.force[d][i]) << "cell " << i;
    }
  // The force took (u_new - u_old)/response on the runs' cells: spot-check against the definition.
  std::size_t changed = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int d = 0; d < 3; ++d)
      if (b.u[d][i] != before.u[d][i]) {
        ++changed;
        // Forces of ~3e-3: 1e-17 is a few ulps, far below a wrong cell's change.
        ASSERT_NEAR(b.force[d][i], before.force[d][i] + (b.u[d][i] - before.u[d][i]) / 0.3, 1e-17) << i;
      }
  EXPECT_GT(changed, std::size_t(1000));
}

TEST(BlockForcing, RefusesAStencilOutsideItsBlock) {
  Grid<double> g({30, 30, 30}, {true, true, true}, 1.0);
  RigidBodies bodies;
  bodies.add_body(bodies.add_template(sphere_markers(4.0, 0.7)), {15, 15, 15});
  MarkerSet m;
  pose_markers(bodies, m);
  GridBlock block;
  block.reshape({12, 12, 12}, {6, 6, 6}); // far too small
  block.gather(g.view());
  BlockForcingScratch s;
  EXPECT_THROW(
      block_direct_forcing(g.n, g.periodic, 1.0, Kernel::Roma3, block, m, 0, m.size(), ForcingConfig{}, s),
      std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
