// Moments of the regularised delta kernels and the wall / periodic treatment of their stencils.
#include "ibm/kernel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace lbmix::ibm {
namespace {

// Sums of ≤ 4 weights of order 1, each from one sqrt or cos: round-off is a few 1e-16. 1e-14 leaves
// room for that and is ten orders of magnitude below any error of a wrong formula.
constexpr double round_off = 1e-14;

const Kernel all_kernels[] = {Kernel::Linear2, Kernel::Roma3, Kernel::Peskin4, Kernel::Cosine4};

struct Moments {
  double m0 = 0, m1 = 0, m2 = 0, even = 0, odd = 0, squares = 0;
};

Moments moments(Kernel k, double s, int n, bool periodic) {
  const AxisStencil st = make_axis_stencil(k, s, n, periodic);
  Moments m;
  for (int j = 0; j < kernel_width(k); ++j) {
    const double d = (st.lo + j) - s; // unwrapped offset of the node from the marker
    m.m0 += st.w[j];
    m.m1 += d * st.w[j];
    m.m2 += d * d * st.w[j];
    ((st.lo + j) % 2 == 0 ? m.even : m.odd) += st.w[j];
    m.squares += st.w[j] * st.w[j];
  }
  return m;
}

// Positions across one cell, including the break points of the kernels (integers and halves).
template <class F>
void for_positions(F&& f) {
  for (int i = 0; i <= 400; ++i)
    f(20.0 + i / 400.0);
}

TEST(Kernel, PartitionOfUnityAndFirstMomentInTheInterior) {
  for (Kernel k : all_kernels) {
    double worst0 = 0, worst1 = 0;
    for_positions([&](double s) {
      const Moments m = moments(k, s, 64, true);
      worst0 = std::max(worst0, std::fabs(m.m0 - 1.0));
      if (k == Kernel::Cosine4) {
        // Cosine4's first moment is not zero; summed by hand over the 4 nodes it is
        // 1/2 - t + (sin(πt/2) - cos(πt/2))/2 with t = s - floor(s). Checking that closed form
        // checks the kernel; its largest value is about 0.021 h.
        const double t = s - std::floor(s);
        const double expect =
            0.5 - t + 0.5 * (std::sin(0.5 * std::numbers::pi * t) - std::cos(0.5 * std::numbers::pi * t));
        worst1 = std::max(worst1, std::fabs(m.m1 - expect));
      } else {
        worst1 = std::max(worst1, std::fabs(m.m1));
      }
    });
    EXPECT_LT(worst0, round_off) << kernel_name(k);
    EXPECT_LT(worst1, round_off) << kernel_name(k);
    std::printf("%s: max |Σw - 1| = %.1e, max first-moment error = %.1e\n",
                std::string(kernel_name(k)).c_str(), worst0, worst1);
  }
}

TEST(Kernel, CosineFirstMomentIsNotExact) {
  // Documents why Cosine4 is excluded from the torque-conservation test: at t = 0.25 the closed
  // form above gives 0.25 + (sin(π/8) - cos(π/8))/2 ≈ -0.0206, far more than round-off.
  const Moments m = moments(Kernel::Cosine4, 20.25, 64, true);
  EXPECT_GT(std::fabs(m.m1), 1e-3);
}

TEST(Kernel, StencilWeightsAreThePhiFormula) {
  // axis_stencil evaluates the weights with one shared root per axis; they must be φ(|x_node - s|).
  for (Kernel k : all_kernels) {
    double worst = 0;
    for_positions([&](double s) {
      const AxisStencil st = make_axis_stencil(k, s, 64, true);
      for (int j = 0; j < kernel_width(k); ++j)
        worst = std::max(worst, std::fabs(st.w[j] - kernel_phi(k, (st.lo + j) - s)));
      // Every node within the support is in the stencil: the one just outside has φ = 0.
      worst = std::max(worst, kernel_phi(k, (st.lo - 1) - s));
      worst = std::max(worst, kernel_phi(k, (st.lo + kernel_width(k)) - s));
    });
    // The two forms differ only in rounding of a few operations on numbers of order 1.
    EXPECT_LT(worst, 1e-15) << kernel_name(k);
  }
}

TEST(Kernel, DefiningSumsOfRomaAndPeskin) {
  // Roma et al. 1999 construct the 3-point kernel from Σφ = 1, Σrφ = 0 and Σφ² = 1/2; Peskin 2002
  // the 4-point one from Σ_even φ = Σ_odd φ = 1/2, Σrφ = 0 and Σφ² = 3/8. Both hold for every position.
  double roma_sq = 0, peskin_sq = 0, peskin_parity = 0;
  for_positions([&](double s) {
    const Moments r = moments(Kernel::Roma3, s, 64, true);
    const Moments p = moments(Kernel::Peskin4, s, 64, true);
    roma_sq = std::max(roma_sq, std::fabs(r.squares - 0.5));
    peskin_sq = std::max(peskin_sq, std::fabs(p.squares - 0.375));
    peskin_parity = std::max({peskin_parity, std::fabs(p.even - 0.5), std::fabs(p.odd - 0.5)});
  });
  EXPECT_LT(roma_sq, round_off);
  EXPECT_LT(peskin_sq, round_off);
  EXPECT_LT(peskin_parity, round_off);
}

TEST(Kernel, ContinuousAtBreakPointsAndZeroAtSupportEdge) {
  // A jump at a break point would make interpolated velocities jump as markers move.
  constexpr double e = 1e-9; // φ' is bounded by ~2 (Roma near r = 0.5), so φ changes < 1e-8 over e.
  for (Kernel k : all_kernels) {
    const double hw = kernel_half_width(k);
    for (double r = 0.5; r <= hw; r += 0.5)
      EXPECT_NEAR(kernel_phi(k, r - e), kernel_phi(k, r + e), 1e-8) << r;
    EXPECT_EQ(kernel_phi(k, hw), 0.0) << kernel_name(k);
    EXPECT_NEAR(kernel_phi(k, hw - e), 0.0, 1e-8) << kernel_name(k);
  }
}

TEST(Kernel, WallStencilsDropNodesBeyondThePlaneAndKeepUnity) {
  // Wall planes at -0.5 and n - 0.5; markers anywhere between them.
  const int n = 16;
  for (Kernel k : all_kernels) {
    for (int i = 0; i <= 400; ++i) {
      const double s = -0.5 + (n * i) / 400.0;
      const AxisStencil st = make_axis_stencil(k, s, n, false);
      double sum = 0;
      for (int j = 0; j < kernel_width(k); ++j) {
        ASSERT_GE(st.node[j], 0);
        ASSERT_LT(st.node[j], n);
        const int unwrapped = st.lo + j;
        if (unwrapped < 0 || unwrapped >= n) {
          EXPECT_EQ(st.w[j], 0.0) << kernel_name(k) << " s=" << s;
        }
        sum += st.w[j];
      }
      EXPECT_NEAR(sum, 1.0, round_off) << kernel_name(k) << " s=" << s;
    }
  }
}

TEST(Kernel, InteriorWallStencilIsTheFreeStencil) {
  // Away from the walls nothing is renormalised: the weights are bit-for-bit those of a periodic axis.
  for (Kernel k : all_kernels) {
    const AxisStencil a = make_axis_stencil(k, 7.3, 16, false);
    const AxisStencil b = make_axis_stencil(k, 7.3, 16, true);
    for (int j = 0; j < 4; ++j) {
      EXPECT_EQ(a.w[j], b.w[j]);
      EXPECT_EQ(a.node[j], b.node[j]);
    }
  }
}

TEST(Kernel, PeriodicStencilsWrap) {
  const int n = 10;
  for (Kernel k : all_kernels) {
    for (double s : {-0.3, 0.2, 9.6, 10.4, -10.7}) {
      const AxisStencil st = make_axis_stencil(k, s, n, true);
      double sum = 0;
      for (int j = 0; j < kernel_width(k); ++j) {
        const int expect = ((st.lo + j) % n + n) % n;
        EXPECT_EQ(st.node[j], expect);
        sum += st.w[j];
      }
      EXPECT_NEAR(sum, 1.0, round_off);
      // The same weights as for the image position one period on (shifting s by n changes the
      // offsets by round-off of s + n only, < 1e-14 for |s| ≤ 20).
      const AxisStencil img = make_axis_stencil(k, s + n, n, true);
      for (int j = 0; j < 4; ++j) {
        EXPECT_NEAR(st.w[j], img.w[j], round_off);
        EXPECT_EQ(st.node[j], img.node[j]);
      }
    }
  }
}

TEST(Kernel, StencilNodesAreAxisStencilsNodes) {
  // axis_stencil_nodes against axis_stencil: markers on a grid of 1/16 cells (node positions and
  // half-way points included) from 3 cells before an axis to 3 beyond it, axes of 1 to 12 nodes,
  // periodic and with walls (nodes dropped and moved inside), every kernel.
  for (Kernel k : all_kernels)
    for (int n = 1; n <= 12; ++n)
      for (bool periodic : {false, true})
        for (int q = -48; q <= 16 * (n + 3); ++q) {
          const double s = q / 16.0;
          const AxisStencil st = make_axis_stencil(k, s, n, periodic);
          int node[4] = {-1, -1, -1, -1};
          EXPECT_EQ(axis_stencil_nodes(k, s, n, periodic, node), st.lo) << kernel_name(k) << " s " << s;
          for (int j = 0; j < kernel_width(k); ++j)
            EXPECT_EQ(node[j], st.node[std::size_t(j)])
                << kernel_name(k) << " s " << s << " n " << n << (periodic ? " periodic" : " walls");
        }
}

TEST(Kernel, ParseNames) {
  for (Kernel k : all_kernels)
    EXPECT_EQ(parse_kernel(kernel_name(k)), k);
  EXPECT_THROW(parse_kernel("roma"), std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
