#pragma once
// The diagnostics of every figure of Derksen (2012) for the stirred tank (scenarios/tank.hpp), as an
// observer of the run driver that writes documented datasets under /tank in run.h5 (through the
// run's RunOutput, replaced at each commit) and the tank's summary figures.
//
//   Figs. 3, 9, 14  /series/tank (a run series, so that --resume trims it like the others): per
//                   sample, tN, <z_p>/H and rms z_p'/H (mass-averaged and per kind), the power
//                   number N_p = 2 pi N T/(rho N^3 D^5) from the impeller's torque, the spheres in
//                   contact with the impeller and the largest overlap
//   Fig. 4          /tank/slip/tN_<t>: per sphere Re_slip = |u_p - u| 2a/nu with u the liquid velocity
//                   averaged over the liquid part of a cube of side 3a and of 4a around the sphere
//   Figs. 5, 10, 15 /tank/profiles/<window>: vertical profiles per kind, averaged over horizontal
//                   slices (node layers, /tank/z_over_H) and the window: solids volume fraction,
//                   <|u_p|>/v_tip, <|omega_p|>/Omega; "initial" and the average window included
//   Figs. 6, 7      /tank/planes: time averages over the average window of the solids fraction in
//                   the vertical mid-plane and in the plane z = a0, the liquid and the solids
//                   velocity magnitude in the vertical mid-plane
//   Fig. 11         /tank/near_bottom: speed distribution of spheres with z_p <= 1.01 a (a: the
//                   sphere's radius, a0 in the paper's cases) and the distribution of the times
//                   they lie still (|u_p| <= 5e-3 v_tip)
//   Fig. 12         /tank/angle_resolved: averages in the horizontal plane at the impeller's lower
//                   edge, conditioned on the impeller at 45 degrees (mod 90): solids fraction and
//                   vertical particle velocity
// Every dataset says what it holds in its `description` attribute; all are normalised
// (dimensionless) but the series' step and impeller torque (lattice units). validation/tank/plot_tank.py
// draws the figures. Heights z_p are measured from the floor (lattice z + 1/2); tN is time in revolutions.
#include "coupling/io/output.hpp"
#include "coupling/run/driver.hpp"
#include "coupling/scenarios/tank.hpp"

#include <memory>

namespace lbmix::coupling {

// The closed forms and rules the diagnostics are built of (tank_diagnostics.cpp says why).
// Volume of the part of a sphere (centre height zc, radius a) between the horizontal planes z1 < z2.
double sphere_slab_volume(double zc, double a, double z1, double z2);
// The fraction of a sphere's volume on the far side of a plane at distance d = a - h from its
// centre (a cap of height h = overlap), as a function of h/a: (h/a)^2 (3 - h/a)/4; 0 for h <= 0, 1
// for h >= 2a. The impeller overlap of the paper ("limits overlap ... to 0.5% of the sphere volume").
double cap_volume_fraction(double overlap_over_radius);
// Whether step `step` is the step nearest to the impeller standing at `position_degrees` (mod
// 360/blades). The position is the angle by which blade 0 lies clockwise from +x seen from the top
// (the sense the impeller turns), 360 n/spr - initial at step n, where blade 0 lies
// `initial_degrees` counter-clockwise from +x at t = 0. Picked: the step n with n - n_k in
// [-1/2, 1/2) for a target n_k = (position + initial + k 360/blades) spr/360, so exactly one step
// per blade passage.
bool at_impeller_position(long long step, double steps_per_revolution, double position_degrees, int blades,
                          double initial_degrees = 0.0);

class TankDiagnostics final : public Observer {
public:
  // `out` and `geometry` must outlive the observer. `impeller_body` is the impeller's body index in
  // the state; the kind of sphere i is its type tag (SystemState::spheres.type[i], 0 or 1).
  TankDiagnostics(RunOutput& out, const TankGeometry& geometry, const TankDiagnosticsConfig& cfg,
                  std::size_t impeller_body);
  ~TankDiagnostics() override;
  std::string name() const override { return "tank"; }
  ObserverAction on_step(SystemState& s, const StepReport& r, const StepPhase& p) override;
  void on_finish(SystemState& s, const StepPhase& p) override;
  void save(CheckpointWriter& w, const std::string& prefix) const override;
  void load(const CheckpointReader& r, const std::string& prefix) override;

  // Summary figures (summary.json): z_mean_over_H_initial, z_mean_over_H_max, tN_at_z_mean_max,
  // z_mean_over_H_last, power_number_mean (over the average window, or the whole run if it ends
  // before), impeller_overlap_max (fraction of a sphere's volume), impeller_contacts (first
  // detections), and the rest of what the run measured.
  void add_figures(FlatJson& json) const;

  // Samples taken so far: of the series, in the average window (planes), and phase-locked (Fig. 12).
  long long series_samples() const;
  long long average_window_samples() const;
  long long angle_resolved_samples() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace lbmix::coupling
