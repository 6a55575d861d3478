#pragma once
// The diagnostics of every figure of Derksen (2012) for the stirred tank (scenarios/tank.hpp), as an
// observer of the run driver that writes documented datasets under /tank in run.h5 (through the
// run's RunOutput, replaced at each commit) and the tank's summary figures.
//
//   Figs. 3, 9, 14  /tank/series: per sample, tN, <z_p>/H and rms z_p'/H (mass-averaged and per
//                   kind), the power number N_p = 2 pi N T/(rho N^3 D^5) from the impeller's torque,
//                   the spheres in contact with the impeller and the largest overlap
//   Fig. 4          /tank/slip/<tN>: per sphere Re_slip = |u_p - u| 2a/nu with u the liquid velocity
//                   averaged over the liquid part of a cube of side 3a and of 4a around the sphere
//   Figs. 5, 10, 15 /tank/profiles/<window>: vertical profiles per kind, averaged over horizontal
//                   slices and the window: solids volume fraction, <|u_p|>/v_tip, <|omega_p|>/Omega
//   Figs. 6, 7      /tank/planes: time averages over the average window of the solids fraction in
//                   the vertical mid-plane and in the plane z = a0, the liquid and the solids
//                   velocity magnitude in the vertical mid-plane
//   Fig. 11         /tank/near_bottom: speed distribution of spheres with z_p <= 1.01 a0 and the
//                   distribution of the times they lie still (|u_p| <= 5e-3 v_tip)
//   Fig. 12         /tank/angle_resolved: averages in the horizontal plane at the impeller's lower
//                   edge, conditioned on the impeller at 45 degrees (mod 90): solids fraction and
//                   vertical particle velocity
// Heights z_p are measured from the floor (lattice z + 1/2); tN is time in revolutions.
#include "coupling/io/output.hpp"
#include "coupling/run/driver.hpp"
#include "coupling/scenarios/tank.hpp"

#include <memory>

namespace lbmix::coupling {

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

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace lbmix::coupling
