#pragma once
// Regularised delta kernels of the immersed-boundary method and their one-dimensional stencils.
//
// The 3-D kernel is the tensor product δ_h(x) = φ(x/h) φ(y/h) φ(z/h) / h³ (Peskin 2002, Acta
// Numerica 11:479, §6). Interpolation and spreading use the same weights w = h³ δ_h (the product of
// the three 1-D weights), which makes them adjoint (see transfer.hpp).
//
// φ(r), r = |x - x_node|/h:
//   Linear2 (2-point hat):   1 - r                                       r < 1
//   Roma3   (Roma, Peskin & Berger 1999, JCP 153:509; as used by Uhlmann 2005, JCP 209:448):
//                            (1 + √(1 - 3r²))/3                           r < 0.5
//                            (5 - 3r - √(1 - 3(1 - r)²))/6                0.5 ≤ r < 1.5
//   Peskin4 (Peskin 2002, §6):
//                            (3 - 2r + √(1 + 4r - 4r²))/8                 r < 1
//                            (5 - 2r - √(-7 + 12r - 4r²))/8               1 ≤ r < 2
//   Cosine4 (Peskin 1977, the 4-point cosine):
//                            (1 + cos(πr/2))/4                            r < 2
// Linear2, Roma3 and Peskin4 have an exact zeroth and first moment on the infinite lattice
// (Σφ = 1, Σ(x_node - x)φ = 0 for every x); Cosine4 has an exact zeroth moment only, its first
// moment is small but not zero (tests/ibm/kernel_test.cpp measures it).
//
// Near a wall the nodes beyond the wall plane are dropped and the remaining weights of that axis
// renormalised to sum 1. This preserves the partition of unity (so total force is conserved by
// spreading and a uniform velocity is interpolated exactly) and adjointness (the same weights are
// used both ways); it does not preserve the first moment there, so torque is conserved exactly by
// spreading only for markers whose support does not touch a wall. Across a periodic face node
// indices wrap modulo n.
#include <array>
#include <cmath>
#include <string_view>

namespace lbmix::ibm::detail {
// max(x, 0) without a libm call (std::fmax is not always inlined); guards square roots against
// round-off at the ends of their ranges.
inline double clip0(double x) {
  return x > 0.0 ? x : 0.0;
}
} // namespace lbmix::ibm::detail

namespace lbmix::ibm {

enum class Kernel { Linear2, Roma3, Peskin4, Cosine4 };

std::string_view kernel_name(Kernel k);
// Parses "linear2", "roma3", "peskin4", "cosine4"; throws std::invalid_argument naming the value.
Kernel parse_kernel(std::string_view name);

// Compile-time properties of each kernel: support half-width in units of h, number of nodes per
// axis in a stencil (ceil of the support width), φ, and `weights`, the `width` values φ(|lo + k - s|)
// written out with the shared square root (or sine and cosine) taken once; tests check that they
// equal φ. `vector_weights`: weights() evaluated in a vector loop gives the scalar values bit for
// bit (only +, -, *, / and square roots, which vector units round as scalar ones do).
template <Kernel K>
struct KernelTraits;

template <>
struct KernelTraits<Kernel::Linear2> {
  static constexpr bool vector_weights = true;
  static constexpr double half_width = 1.0;
  static constexpr int width = 2;
  static double phi(double r) { return r < 1.0 ? 1.0 - r : 0.0; }
  // Weights of nodes lo, lo + 1 for a marker at s, lo = floor(s - 1) + 1.
  static void weights(double s, int lo, double* w) {
    const double t = s - lo; // in [0, 1)
    w[0] = 1.0 - t;
    w[1] = t;
  }
};

template <>
struct KernelTraits<Kernel::Roma3> {
  static constexpr bool vector_weights = true;
  static constexpr double half_width = 1.5;
  static constexpr int width = 3;
  static double phi(double r) {
    if (r < 0.5)
      return (1.0 + std::sqrt(detail::clip0(1.0 - 3.0 * r * r))) / 3.0;
    if (r < 1.5) {
      const double q = 1.0 - r;
      return (5.0 - 3.0 * r - std::sqrt(detail::clip0(1.0 - 3.0 * q * q))) / 6.0;
    }
    return 0.0;
  }
  // Weights of nodes lo .. lo + 2, lo = floor(s - 1.5) + 1: φ at r = 1 - t, |t|, 1 + t with
  // t = lo + 1 - s in (-1/2, 1/2]; all three branches share √(1 - 3t²), so one root serves all.
  static void weights(double s, int lo, double* w) {
    const double t = (lo + 1) - s;
    const double q = std::sqrt(detail::clip0(1.0 - 3.0 * t * t));
    w[0] = (2.0 + 3.0 * t - q) / 6.0;
    w[1] = (1.0 + q) / 3.0;
    w[2] = (2.0 - 3.0 * t - q) / 6.0;
  }
};

template <>
struct KernelTraits<Kernel::Peskin4> {
  static constexpr bool vector_weights = true;
  static constexpr double half_width = 2.0;
  static constexpr int width = 4;
  static double phi(double r) {
    if (r < 1.0)
      return (3.0 - 2.0 * r + std::sqrt(detail::clip0(1.0 + 4.0 * r - 4.0 * r * r))) / 8.0;
    if (r < 2.0)
      return (5.0 - 2.0 * r - std::sqrt(detail::clip0(-7.0 + 12.0 * r - 4.0 * r * r))) / 8.0;
    return 0.0;
  }
  // Weights of nodes lo .. lo + 3, lo = floor(s - 2) + 1: φ at r = 1 + t, t, 1 - t, 2 - t with
  // t = s - (lo + 1) in [0, 1); all four share √(1 + 4t - 4t²) (Peskin 2002, §6).
  static void weights(double s, int lo, double* w) {
    const double t = s - (lo + 1);
    const double q = std::sqrt(detail::clip0(1.0 + 4.0 * t - 4.0 * t * t));
    w[0] = (3.0 - 2.0 * t - q) / 8.0;
    w[1] = (3.0 - 2.0 * t + q) / 8.0;
    w[2] = (1.0 + 2.0 * t + q) / 8.0;
    w[3] = (1.0 + 2.0 * t - q) / 8.0;
  }
};

template <>
struct KernelTraits<Kernel::Cosine4> {
  // weights() stays scalar: a vectorised sine and cosine need not round as the scalar ones.
  static constexpr bool vector_weights = false;
  static constexpr double half_width = 2.0;
  static constexpr int width = 4;
  static double phi(double r) {
    constexpr double half_pi = 1.57079632679489661923;
    return r < 2.0 ? 0.25 * (1.0 + std::cos(half_pi * r)) : 0.0;
  }
  // Weights of nodes lo .. lo + 3, lo = floor(s - 2) + 1, t = s - (lo + 1) in [0, 1): the cosines
  // at r = 1 + t, t, 1 - t, 2 - t are -sin, cos, sin, -cos of πt/2.
  static void weights(double s, int lo, double* w) {
    constexpr double half_pi = 1.57079632679489661923;
    const double t = s - (lo + 1);
    const double sn = std::sin(half_pi * t), cs = std::cos(half_pi * t);
    w[0] = 0.25 * (1.0 - sn);
    w[1] = 0.25 * (1.0 + cs);
    w[2] = 0.25 * (1.0 + sn);
    w[3] = 0.25 * (1.0 - cs);
  }
};

// Runtime accessors for the same properties.
int kernel_width(Kernel k);
double kernel_half_width(Kernel k);
double kernel_phi(Kernel k, double r);

// The weights of one axis for one marker. Entries past `width` of the kernel are unused.
// Every node index is valid (in [0, n)), also for entries of weight 0, so loops may run over the
// full width without tests. `lo` is the unwrapped, unclamped index of the first entry.
struct AxisStencil {
  std::array<int, 4> node{0, 0, 0, 0};
  std::array<double, 4> w{0.0, 0.0, 0.0, 0.0};
  int lo = 0;
};

// The first stencil node of a marker at coordinate s (in units of h): floor(s - h) + 1 for a
// kernel of half width h (unwrapped, unclamped); and a node index i wrapped into [0, n).
inline int stencil_lo(double s, double half_width) {
  return static_cast<int>(std::floor(s - half_width)) + 1;
}
inline int wrap_node(int i, int n) {
  const int r = i % n;
  return r < 0 ? r + n : r;
}

// Stencil of a marker at coordinate s (in units of h, i.e. position/spacing) along an axis of n
// nodes. Pre: n ≥ 1, s finite. Post: Σw = 1 (to round-off); on a periodic axis the nodes are
// wrapped; on a wall axis nodes outside [0, n) carry weight 0 and the rest are renormalised, but
// only when something was dropped, so interior stencils are bit-for-bit those of the infinite
// lattice. A marker so far beyond a wall that no node keeps weight (not a valid input, but kept
// safe) puts weight 1 on the outermost node.
template <Kernel K>
inline AxisStencil axis_stencil(double s, int n, bool periodic) {
  constexpr int W = KernelTraits<K>::width;
  AxisStencil st;
  st.lo = stencil_lo(s, KernelTraits<K>::half_width);
  KernelTraits<K>::weights(s, st.lo, st.w.data());
  bool dropped = false;
  double sum = 0.0;
  for (int k = 0; k < W; ++k) {
    const int i = st.lo + k;
    double w = st.w[k];
    int node = i;
    if (periodic) {
      node = wrap_node(i, n);
    } else if (i < 0 || i >= n) {
      dropped = dropped || w != 0.0;
      w = 0.0;
      node = i < 0 ? 0 : n - 1;
    }
    st.node[k] = node;
    st.w[k] = w;
    sum += w;
  }
  if (dropped) {
    if (sum > 0.0) {
      for (int k = 0; k < W; ++k)
        st.w[k] /= sum;
    } else {
      st.w = {1.0, 0.0, 0.0, 0.0};
      st.node[0] = s < 0.0 ? 0 : n - 1;
      for (int k = 1; k < W; ++k)
        st.node[k] = st.node[0];
    }
  }
  return st;
}

// Runtime-dispatched form of axis_stencil, for tests and setup code (not for hot loops).
AxisStencil make_axis_stencil(Kernel k, double s, int n, bool periodic);

// The nodes of axis_stencil(s, n, periodic) into node[0 .. width), and its `lo`, without the
// weights: lo .. lo + width - 1, wrapped on a periodic axis; axis_stencil itself where a node would
// leave a wall axis (the one case in which it moves them). For code that needs the cells a
// transfer touches (the coupling's supports), not its weights.
int axis_stencil_nodes(Kernel k, double s, int n, bool periodic, int* node);

} // namespace lbmix::ibm
