#pragma once
// Direct forcing with multi-direct iterations (Uhlmann 2005, JCP 209:448; Breugem 2012,
// JCP 231:4469; Kang & Hassan 2011, IJNMF 66:1132).
//
// The method is written for any explicit fluid solver through one number, `response`: the change of
// the grid velocity at a node per unit force density added there. For lattice Boltzmann with Guo
// forcing the reported velocity already holds half the force, u = (Σcf + F/2)/ρ, so response =
// 1/(2ρ); for a plain explicit Navier-Stokes step it is Δt/ρ.
//
// One iteration (sweep) k:
//   1. interpolate U_l = I u                         (the error U_target - U_l is measured here)
//   2. ΔF_l = (U_target,l - U_l) / response,  F_l += ΔF_l
//   3. f += S ΔF  and  u += response · S ΔF          (so that sweep k + 1 sees the corrected field)
// The sweeps stop after `max_iterations` or once the largest no-slip error |U_target - U_l| over
// all markers falls below `tolerance`. The marker forces are summed over the sweeps (zeroed at the
// start of the call); the grid force is only added to, never cleared (the caller resets it per step).
#include "ibm/grid_view.hpp"
#include "ibm/kernel.hpp"
#include "ibm/markers.hpp"
#include "ibm/transfer.hpp"

#include <vector>

namespace lbmix::ibm {

struct ForcingConfig {
  double response = 0.5;  // velocity change per unit force density (LB, Guo, ρ = 1: 1/2)
  int max_iterations = 2; // forcing sweeps (IAMReX's default LOOP_NS = 2; Breugem's own value unconfirmed)
  double tolerance = 0.0; // stop once the max no-slip error is below this (0: always run max_iterations)
  // Interpolate once more after the last sweep to measure the remaining error (costs one interpolation).
  bool measure_final_error = true;
};

struct NoSlipError {
  double max = 0.0; // max over markers of |U_target - U_interp|
  double rms = 0.0; // root mean square over markers of |U_target - U_interp|
};

struct ForcingReport {
  int iterations = 0;               // forcing sweeps carried out
  std::vector<NoSlipError> history; // error before sweep 1, 2, ... (and after the last if measured)
  NoSlipError final_error;          // the last entry of history
};

// Reads/writes grid.u (corrected) and grid.force (added to); writes m.u_interp and m.force; reads
// m.position, m.u_target, m.area. Pre: plan built for the current positions, grid extent and the
// kernel to use (plan.kernel()); response > 0; max_iterations ≥ 0. The result (grid, markers and
// report) is the same bits for any thread count.
template <class Real>
ForcingReport direct_forcing(const GridView<Real>& grid, const SpreadPlan& plan, MarkerSet& m,
                             const ForcingConfig& cfg);

// No-slip error of the current m.u_interp against m.u_target; the rms sum is taken in fixed-size
// blocks folded in order, so it does not depend on the thread count.
NoSlipError no_slip_error(const MarkerSet& m);

extern template ForcingReport direct_forcing<float>(const GridView<float>&, const SpreadPlan&, MarkerSet&,
                                                    const ForcingConfig&);
extern template ForcingReport direct_forcing<double>(const GridView<double>&, const SpreadPlan&, MarkerSet&,
                                                     const ForcingConfig&);

} // namespace lbmix::ibm
