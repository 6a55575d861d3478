// Interpolation and spreading: adjointness, conservation of force and torque, exactness for uniform
// and linear fields, and the coloured spreading plan against a plain serial loop.
#include "ibm/grid_view.hpp"
#include "ibm/kernel.hpp"
#include "ibm/markers.hpp"
#include "ibm/transfer.hpp"

#include "test_util.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

namespace lbmix::ibm {
namespace {

using test::Random;

const Kernel all_kernels[] = {Kernel::Linear2, Kernel::Roma3, Kernel::Peskin4, Kernel::Cosine4};

struct Layout {
  std::array<bool, 3> periodic;
  const char* name;
};
// Walls on some axes and periodic faces on others, so that every case meets both.
const Layout layouts[] = {{{true, true, true}, "periodic"},
                          {{false, true, true}, "wall_x"},
                          {{true, false, false}, "walls_yz"},
                          {{false, false, false}, "closed"}};

// Markers spread over the whole box: on a wall axis between the wall planes (-0.5 h and
// (n - 0.5) h, so many lie within a kernel width of a wall), on a periodic axis anywhere in an
// unwrapped range two cells beyond both faces (so many straddle a periodic face).
MarkerSet random_markers(const std::array<int, 3>& n, const std::array<bool, 3>& periodic, double h,
                         int count, Random& rng) {
  MarkerSet m;
  for (int l = 0; l < count; ++l) {
    Vec3 x{};
    for (int d = 0; d < 3; ++d)
      x[d] = periodic[d] ? rng.uniform(-2.0, n[d] + 2.0) * h : rng.uniform(-0.5, n[d] - 0.5) * h;
    m.add(x, rng.uniform(0.2, 0.6) * h * h);
    for (int d = 0; d < 3; ++d)
      m.force[d][l] = rng.uniform(-1.0, 1.0);
  }
  return m;
}

std::array<const double*, 3> forces_of(const MarkerSet& m) {
  return {m.force[0].data(), m.force[1].data(), m.force[2].data()};
}

TEST(Transfer, AdjointWithWeights) {
  // Σ_l ΔV_l U_l·F_l = Σ_x h³ u(x)·f(x). A non-unit spacing checks the h factors.
  const std::array<int, 3> n{11, 9, 13};
  const double h = 0.8;
  double worst = 0;
  for (Kernel k : all_kernels) {
    for (const Layout& lay : layouts) {
      Random rng(42);
      Grid<double> grid(n, lay.periodic, h);
      test::fill_random(grid, rng, 1.0);
      MarkerSet m = random_markers(n, lay.periodic, h, 300, rng);
      GridView<double> g = grid.view();
      interpolate(g, k, m);
      SpreadPlan plan;
      plan.build(n, lay.periodic, h, k, m, kernel_width(k));
      spread(g, plan, m, forces_of(m));
      double lhs = 0, scale = 0;
      for (std::size_t l = 0; l < m.size(); ++l) {
        const double dv = m.area[l] * h;
        for (int d = 0; d < 3; ++d) {
          lhs += dv * m.u_interp[d][l] * m.force[d][l];
          scale += dv * std::fabs(m.force[d][l]); // |u| ≤ 1
        }
      }
      double rhs = 0;
      for (int d = 0; d < 3; ++d)
        for (std::size_t i = 0; i < grid.size(); ++i)
          rhs += h * h * h * grid.u[d][i] * grid.force[d][i];
      // Both sides sum the same ~300·64·3 products in another order: round-off ≲ 1e-16 · terms
      // relative to Σ|terms| ≤ scale; 1e-13 is a safe multiple of that.
      EXPECT_NEAR(lhs, rhs, 1e-13 * scale) << kernel_name(k) << " " << lay.name;
      worst = std::max(worst, std::fabs(lhs - rhs) / scale);
    }
  }
  std::printf("adjoint identity: max |<Iu,F> - <u,SF>| / scale = %.1e\n", worst);
}

TEST(Transfer, AdjointInSinglePrecision) {
  const std::array<int, 3> n{12, 10, 8};
  const Layout& lay = layouts[1];
  Random rng(7);
  Grid<float> grid(n, lay.periodic, 1.0);
  test::fill_random(grid, rng, 1.0);
  MarkerSet m = random_markers(n, lay.periodic, 1.0, 200, rng);
  GridView<float> g = grid.view();
  interpolate(g, Kernel::Roma3, m);
  SpreadPlan plan;
  plan.build(n, lay.periodic, 1.0, Kernel::Roma3, m);
  spread(g, plan, m, forces_of(m));
  double lhs = 0, rhs = 0, scale = 0;
  for (std::size_t l = 0; l < m.size(); ++l)
    for (int d = 0; d < 3; ++d) {
      lhs += m.area[l] * m.u_interp[d][l] * m.force[d][l];
      scale += m.area[l] * std::fabs(m.force[d][l]);
    }
  for (int d = 0; d < 3; ++d)
    for (std::size_t i = 0; i < grid.size(); ++i)
      rhs += double(grid.u[d][i]) * double(grid.force[d][i]);
  // The grid force is accumulated in float: each node sum carries a relative error of a few
  // float epsilons (6e-8) per addition, a few dozen additions per node; 1e-5 bounds that.
  EXPECT_NEAR(lhs, rhs, 1e-5 * scale);
}

TEST(Transfer, SpreadConservesTotalForce) {
  // Σ_x h³ f(x) = Σ_l F_l ΔV_l because the weights of every marker sum to one, walls included.
  const std::array<int, 3> n{10, 12, 9};
  const double h = 1.25;
  for (Kernel k : all_kernels) {
    for (const Layout& lay : layouts) {
      Random rng(3);
      Grid<double> grid(n, lay.periodic, h);
      MarkerSet m = random_markers(n, lay.periodic, h, 250, rng);
      SpreadPlan plan;
      plan.build(n, lay.periodic, h, k, m, 4);
      spread(grid.view(), plan, m, forces_of(m));
      for (int d = 0; d < 3; ++d) {
        double markers = 0, nodes = 0, scale = 0;
        for (std::size_t l = 0; l < m.size(); ++l) {
          markers += m.force[d][l] * m.area[l] * h;
          scale += std::fabs(m.force[d][l]) * m.area[l] * h;
        }
        for (double f : grid.force[d])
          nodes += f * h * h * h;
        // Same sums regrouped; see AdjointWithWeights for the round-off bound.
        EXPECT_NEAR(markers, nodes, 1e-13 * scale) << kernel_name(k) << " " << lay.name << " d=" << d;
      }
    }
  }
}

TEST(Transfer, SpreadConservesTorqueAboutAPoint) {
  // Σ_x h³ (x - p) × f(x) = Σ_l ΔV_l (X_l - p) × F_l needs an exact first moment, so this holds for
  // Linear2, Roma3 and Peskin4 for markers whose support touches no wall and does not wrap (a torque
  // about a point is not defined across a periodic face). Markers are kept 3 cells inside.
  const std::array<int, 3> n{14, 12, 16};
  const Vec3 p{3.7, -2.1, 8.4};
  for (Kernel k : {Kernel::Linear2, Kernel::Roma3, Kernel::Peskin4}) {
    Random rng(11);
    Grid<double> grid(n, {false, true, false}, 1.0);
    MarkerSet m;
    for (int l = 0; l < 200; ++l) {
      m.add({rng.uniform(3.0, n[0] - 4.0), rng.uniform(3.0, n[1] - 4.0), rng.uniform(3.0, n[2] - 4.0)},
            rng.uniform(0.2, 0.6));
      for (int d = 0; d < 3; ++d)
        m.force[d][l] = rng.uniform(-1.0, 1.0);
    }
    SpreadPlan plan;
    plan.build(n, grid.periodic, 1.0, k, m);
    spread(grid.view(), plan, m, forces_of(m));
    Vec3 tm{}, tg{};
    double scale = 0;
    for (std::size_t l = 0; l < m.size(); ++l) {
      const double r[3] = {m.position[0][l] - p[0], m.position[1][l] - p[1], m.position[2][l] - p[2]};
      const double* f[3] = {&m.force[0][l], &m.force[1][l], &m.force[2][l]};
      tm[0] += m.area[l] * (r[1] * *f[2] - r[2] * *f[1]);
      tm[1] += m.area[l] * (r[2] * *f[0] - r[0] * *f[2]);
      tm[2] += m.area[l] * (r[0] * *f[1] - r[1] * *f[0]);
      scale += m.area[l] * 20.0 * 3.0; // |r| < 20, |F| ≤ √3
    }
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          const std::size_t i = grid.view().index(x, y, z);
          const double r[3] = {x - p[0], y - p[1], z - p[2]};
          tg[0] += r[1] * grid.force[2][i] - r[2] * grid.force[1][i];
          tg[1] += r[2] * grid.force[0][i] - r[0] * grid.force[2][i];
          tg[2] += r[0] * grid.force[1][i] - r[1] * grid.force[0][i];
        }
    // Regrouped sums again; the lever arms (≤ 20) enter the scale.
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(tm[d], tg[d], 1e-13 * scale) << kernel_name(k) << " d=" << d;
  }
}

TEST(Transfer, InterpolatesUniformFieldsExactlyAndLinearFieldsInTheInterior) {
  // Partition of unity: a uniform velocity is reproduced everywhere, walls and periodic faces
  // included. Exact first moment (not Cosine4): a linear field is reproduced where no wall truncates.
  const std::array<int, 3> n{12, 12, 12};
  for (Kernel k : all_kernels) {
    Grid<double> grid(n, {false, true, false}, 1.0);
    for (int z = 0; z < n[2]; ++z)
      for (int y = 0; y < n[1]; ++y)
        for (int x = 0; x < n[0]; ++x) {
          const std::size_t i = grid.view().index(x, y, z);
          grid.u[0][i] = 0.3;
          grid.u[1][i] = -0.2;
          grid.u[2][i] = 0.1 + 0.01 * x - 0.02 * z; // linear along the wall axes only
        }
    Random rng(5);
    MarkerSet m = random_markers(n, grid.periodic, 1.0, 300, rng);
    interpolate(grid.view(), k, m);
    for (std::size_t l = 0; l < m.size(); ++l) {
      // Weights sum to one to ~1e-15; times |u| < 1.
      EXPECT_NEAR(m.u_interp[0][l], 0.3, 1e-14);
      EXPECT_NEAR(m.u_interp[1][l], -0.2, 1e-14);
      const double x = m.position[0][l], z = m.position[2][l];
      const double hw = kernel_half_width(k);
      // No node beyond a wall (index -1 or n) within the support half-width.
      const bool interior = x + 1.0 >= hw && n[0] - x >= hw && z + 1.0 >= hw && n[2] - z >= hw;
      if (k != Kernel::Cosine4 && interior) {
        EXPECT_NEAR(m.u_interp[2][l], 0.1 + 0.01 * x - 0.02 * z, 1e-14);
      }
    }
  }
}

TEST(Transfer, ColouredPlanMatchesASerialLoop) {
  // The plan must visit every marker exactly once and put its weights where a plain loop does.
  const std::array<int, 3> n{37, 20, 45}; // odd and even brick counts, a remainder brick
  for (Kernel k : all_kernels) {
    for (const Layout& lay : layouts) {
      Random rng(9);
      MarkerSet m = random_markers(n, lay.periodic, 1.0, 2000, rng);
      Grid<double> a(n, lay.periodic, 1.0), b(n, lay.periodic, 1.0);
      SpreadPlan plan;
      plan.build(n, lay.periodic, 1.0, k, m, 5);
      spread(a.view(), plan, m, forces_of(m), 1.0, 0.5);
      std::size_t visited = 0;
      for (int c = 0; c < SpreadPlan::num_colours; ++c)
        for (auto brick : plan.bricks_of_colour(c))
          visited += plan.markers_of_brick(brick).size();
      EXPECT_EQ(visited, m.size());
      const GridView<double> g = b.view();
      for (std::size_t l = 0; l < m.size(); ++l) {
        AxisStencil s[3];
        for (int d = 0; d < 3; ++d)
          s[d] = make_axis_stencil(k, m.position[d][l], n[d], lay.periodic[d]);
        const int w = kernel_width(k);
        for (int kz = 0; kz < w; ++kz)
          for (int ky = 0; ky < w; ++ky)
            for (int kx = 0; kx < w; ++kx) {
              const std::size_t i = g.index(s[0].node[kx], s[1].node[ky], s[2].node[kz]);
              const double wt = s[2].w[kz] * s[1].w[ky] * s[0].w[kx] * m.area[l];
              for (int d = 0; d < 3; ++d) {
                b.force[d][i] += wt * m.force[d][l];
                b.u[d][i] += 0.5 * wt * m.force[d][l];
              }
            }
      }
      double worst = 0;
      for (int d = 0; d < 3; ++d)
        for (std::size_t i = 0; i < a.size(); ++i) {
          worst = std::max(worst, std::fabs(a.force[d][i] - b.force[d][i]));
          worst = std::max(worst, std::fabs(a.u[d][i] - b.u[d][i]));
        }
      // Node values are sums of O(10) terms of size ≤ 0.6 in a different order: differences of a
      // few 1e-16; 1e-13 bounds them.
      EXPECT_LT(worst, 1e-13) << kernel_name(k) << " " << lay.name;
    }
  }
}

TEST(Transfer, BricksOfOneColourTouchDisjointNodes) {
  // The race-freedom invariant of the plan, checked directly: within a colour, no node is reached by
  // markers of two different bricks. Extents give odd brick counts on periodic axes (37/5 → 7) and
  // remainder bricks; brick = kernel width is the tightest allowed.
  const std::array<int, 3> n{37, 20, 45};
  for (Kernel k : all_kernels) {
    for (const Layout& lay : layouts) {
      for (int brick : {kernel_width(k), 5}) {
        Random rng(13);
        MarkerSet m = random_markers(n, lay.periodic, 1.0, 4000, rng);
        SpreadPlan plan;
        plan.build(n, lay.periodic, 1.0, k, m, brick);
        const GridView<double> g{n, lay.periodic, 1.0, {}, {}};
        std::size_t conflicts = 0;
        for (int c = 0; c < SpreadPlan::num_colours; ++c) {
          std::vector<std::int32_t> owner(g.size(), -1);
          for (const std::int32_t b : plan.bricks_of_colour(c))
            for (const std::uint32_t l : plan.markers_of_brick(b)) {
              AxisStencil s[3];
              for (int d = 0; d < 3; ++d)
                s[d] = make_axis_stencil(k, m.position[d][l], n[d], lay.periodic[d]);
              for (int kz = 0; kz < kernel_width(k); ++kz)
                for (int ky = 0; ky < kernel_width(k); ++ky)
                  for (int kx = 0; kx < kernel_width(k); ++kx) {
                    std::int32_t& o = owner[g.index(s[0].node[kx], s[1].node[ky], s[2].node[kz])];
                    if (o != -1 && o != b)
                      ++conflicts;
                    o = b;
                  }
            }
        }
        EXPECT_EQ(conflicts, 0u) << kernel_name(k) << " " << lay.name << " brick " << brick;
      }
    }
  }
}

TEST(Transfer, PlanRejectsBricksNarrowerThanTheKernel) {
  MarkerSet m;
  m.add({1.0, 1.0, 1.0}, 1.0);
  SpreadPlan plan;
  EXPECT_THROW(plan.build({8, 8, 8}, {true, true, true}, 1.0, Kernel::Peskin4, m, 3), std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
