#include "ibm/direct_forcing.hpp"

#include "transfer_impl.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace lbmix::ibm {

NoSlipError no_slip_error(const MarkerSet& m) {
  // Fixed blocks (independent of the thread count), each summed serially, folded in order.
  constexpr std::ptrdiff_t blocks = 256;
  std::array<double, blocks> sum{};
  std::array<double, blocks> big{};
  const auto count = static_cast<std::ptrdiff_t>(m.size());
#pragma omp parallel for schedule(static) if (count > parallel_min_markers)
  for (std::ptrdiff_t b = 0; b < blocks; ++b) {
    const std::ptrdiff_t first = count * b / blocks, last = count * (b + 1) / blocks;
    double s = 0.0, mx = 0.0;
    for (std::ptrdiff_t l = first; l < last; ++l) {
      const double ex = m.u_target[0][l] - m.u_interp[0][l];
      const double ey = m.u_target[1][l] - m.u_interp[1][l];
      const double ez = m.u_target[2][l] - m.u_interp[2][l];
      const double e2 = ex * ex + ey * ey + ez * ez;
      s += e2;
      mx = std::max(mx, e2);
    }
    sum[b] = s;
    big[b] = mx;
  }
  double s = 0.0, mx = 0.0;
  for (std::ptrdiff_t b = 0; b < blocks; ++b) {
    s += sum[b];
    mx = std::max(mx, big[b]);
  }
  NoSlipError e;
  e.max = std::sqrt(mx);
  e.rms = count > 0 ? std::sqrt(s / static_cast<double>(count)) : 0.0;
  return e;
}

namespace {

template <Kernel K, class Real>
ForcingReport forcing_k(const GridView<Real>& g, const SpreadPlan& plan, MarkerSet& m,
                        const ForcingConfig& cfg) {
  const auto count = static_cast<std::ptrdiff_t>(m.size());
  const double inv_response = 1.0 / cfg.response;
#pragma omp parallel for schedule(static) if (count > parallel_min_markers)
  for (std::ptrdiff_t l = 0; l < count; ++l)
    for (int d = 0; d < 3; ++d)
      m.force[d][l] = 0.0;

  // ΔF_l = (U_target - U_interp)/response, from the interpolation of this sweep.
  const auto increment = [&m, inv_response](std::uint32_t l) {
    return Vec3{(m.u_target[0][l] - m.u_interp[0][l]) * inv_response,
                (m.u_target[1][l] - m.u_interp[1][l]) * inv_response,
                (m.u_target[2][l] - m.u_interp[2][l]) * inv_response};
  };

  ForcingReport report;
  for (int it = 0;; ++it) {
    if (it == cfg.max_iterations && !cfg.measure_final_error)
      break;
    detail::interpolate_k<K>(g, m, parallel_min_transfer_markers);
    report.history.push_back(no_slip_error(m));
    if (it == cfg.max_iterations || report.history.back().max < cfg.tolerance)
      break;
#pragma omp parallel for schedule(static) if (count > parallel_min_markers)
    for (std::ptrdiff_t l = 0; l < count; ++l) {
      const Vec3 dF = increment(static_cast<std::uint32_t>(l));
      for (int d = 0; d < 3; ++d)
        m.force[d][l] += dF[d];
    }
    // f += S ΔF, u += response · S ΔF (the multidirect correction of Breugem 2012).
    detail::spread_k<K>(g, plan, m, increment, 1.0, cfg.response, parallel_min_transfer_markers);
    ++report.iterations;
  }
  if (!report.history.empty())
    report.final_error = report.history.back();
  return report;
}

} // namespace

template <class Real>
ForcingReport direct_forcing(const GridView<Real>& grid, const SpreadPlan& plan, MarkerSet& m,
                             const ForcingConfig& cfg) {
  if (!(cfg.response > 0.0))
    throw std::invalid_argument("ibm::direct_forcing: response must be > 0");
  if (cfg.max_iterations < 0)
    throw std::invalid_argument("ibm::direct_forcing: max_iterations must be >= 0");
  if (plan.extent() != grid.n || plan.marker_count() != m.size())
    throw std::invalid_argument("ibm::direct_forcing: plan built for another grid or marker set");
  return detail::with_kernel(plan.kernel(), [&]<Kernel K>() { return forcing_k<K>(grid, plan, m, cfg); });
}

template ForcingReport direct_forcing<float>(const GridView<float>&, const SpreadPlan&, MarkerSet&,
                                             const ForcingConfig&);
template ForcingReport direct_forcing<double>(const GridView<double>&, const SpreadPlan&, MarkerSet&,
                                              const ForcingConfig&);

} // namespace lbmix::ibm
