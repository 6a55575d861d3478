#include "ibm/kernel.hpp"

#include <stdexcept>
#include <string>

namespace lbmix::ibm {

std::string_view kernel_name(Kernel k) {
  switch (k) {
  case Kernel::Linear2:
    return "linear2";
  case Kernel::Roma3:
    return "roma3";
  case Kernel::Peskin4:
    return "peskin4";
  case Kernel::Cosine4:
    return "cosine4";
  }
  return "unknown";
}

Kernel parse_kernel(std::string_view name) {
  for (Kernel k : {Kernel::Linear2, Kernel::Roma3, Kernel::Peskin4, Kernel::Cosine4})
    if (name == kernel_name(k))
      return k;
  throw std::invalid_argument("ibm kernel: '" + std::string(name) +
                              "' is not one of linear2, roma3, peskin4, cosine4");
}

namespace {
template <class F>
auto dispatch(Kernel k, F&& f) {
  switch (k) {
  case Kernel::Linear2:
    return f(KernelTraits<Kernel::Linear2>{});
  case Kernel::Roma3:
    return f(KernelTraits<Kernel::Roma3>{});
  case Kernel::Peskin4:
    return f(KernelTraits<Kernel::Peskin4>{});
  case Kernel::Cosine4:
    return f(KernelTraits<Kernel::Cosine4>{});
  }
  throw std::invalid_argument("ibm kernel: invalid enumerator");
}
} // namespace

int kernel_width(Kernel k) {
  return dispatch(k, [](auto t) { return decltype(t)::width; });
}

double kernel_half_width(Kernel k) {
  return dispatch(k, [](auto t) { return decltype(t)::half_width; });
}

double kernel_phi(Kernel k, double r) {
  return dispatch(k, [r](auto t) { return decltype(t)::phi(r < 0.0 ? -r : r); });
}

AxisStencil make_axis_stencil(Kernel k, double s, int n, bool periodic) {
  switch (k) {
  case Kernel::Linear2:
    return axis_stencil<Kernel::Linear2>(s, n, periodic);
  case Kernel::Roma3:
    return axis_stencil<Kernel::Roma3>(s, n, periodic);
  case Kernel::Peskin4:
    return axis_stencil<Kernel::Peskin4>(s, n, periodic);
  case Kernel::Cosine4:
    return axis_stencil<Kernel::Cosine4>(s, n, periodic);
  }
  throw std::invalid_argument("ibm kernel: invalid enumerator");
}

int axis_stencil_nodes(Kernel k, double s, int n, bool periodic, int* node) {
  return dispatch(k, [&](auto t) {
    using T = decltype(t);
    const int lo = stencil_lo(s, T::half_width);
    if (periodic) {
      int i = wrap_node(lo, n);
      for (int j = 0; j < T::width; ++j, i = i + 1 == n ? 0 : i + 1)
        node[j] = i;
    } else if (lo >= 0 && lo + T::width <= n) {
      for (int j = 0; j < T::width; ++j)
        node[j] = lo + j;
    } else {
      const AxisStencil st = make_axis_stencil(k, s, n, false);
      for (int j = 0; j < T::width; ++j)
        node[j] = st.node[std::size_t(j)];
    }
    return lo;
  });
}

} // namespace lbmix::ibm
