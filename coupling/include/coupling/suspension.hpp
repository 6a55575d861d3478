#pragma once
// The coupled time step: lattice-Boltzmann fluid, immersed-boundary no-slip on every sphere,
// hard-sphere events and lubrication. The order of the substeps reads off step() (design.md):
//   1. fluid      collide and stream with the force density of the previous step (Guo forcing)
//   2. ibm        reset the IB part of the force to the body force; interpolate the fluid velocity
//                 at the markers of every sphere (at its current pose), multi-direct forcing to
//                 the rigid surface velocity, spread; sum force and torque per sphere
//   3. particles  velocity update of the free spheres (particles/velocity_update.hpp);
//                 lubrication, sphere-wall and sphere-sphere, backward Euler on every contact, after
//                 the update (particles/implicit_lubrication.hpp; its force is recorded for fixed and
//                 driven spheres too); motion with hard-sphere events inside the step; new pose of
//                 the markers
//
// Particle velocity update (the physics: particles/velocity_update.hpp). The IB force F_ib contains
// the rate of change of the momentum of the fluid inside the sphere, which a real solid does not
// have. Three updates are offered:
// - InternalMomentum (default; Breugem 2012): the internal fluid's momentum is measured here on the
//   grid, P = rho_f sum_cells phi u, L = rho_f sum phi (x - c) x u (phi the cell's volume fraction
//   inside the hydrodynamic radius), and its increments are handed to the kernel.
// - SplitDerivative (Feng & Michaelides 2009; the paper's choice): the internal fluid as a rigidly
//   co-moving mass, lagged one step. Offered for comparison.
// - RigidInternalFluid (Uhlmann 2005): unstable below rho_p/rho_f ~ 1.2.
//
// Radii: markers sit on the input radius a_g; mass, buoyancy, collisions and lubrication use the
// hydrodynamic radius a (Ladd 1994; the paper: a = 6 from a_g = 5.52 at nu = 0.003).
// Units: lattice units throughout (dx = dt = 1, rho_f = 1).
#include "coupling/timers.hpp"

#include "ibm/direct_forcing.hpp"
#include "ibm/rigid_bodies.hpp"
#include "ibm/transfer.hpp"
#include "lbm/lattice.hpp"
#include "particles/hard_sphere_events.hpp"
#include "particles/implicit_lubrication.hpp"
#include "particles/sphere_set.hpp"
#include "particles/velocity_update.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace lbmix::coupling {

enum class SphereMotion { Free, Fixed, Driven };
enum class ParticleIntegrator { InternalMomentum, SplitDerivative, RigidInternalFluid };

struct SphereInit {
  Eigen::Vector3d position{0.0, 0.0, 0.0};
  Eigen::Vector3d velocity{0.0, 0.0, 0.0};         // initial, or prescribed for Driven
  Eigen::Vector3d angular_velocity{0.0, 0.0, 0.0}; // initial, or prescribed for Driven
  double radius = 6.0;                             // hydrodynamic radius a
  double input_radius = 0.0;                       // a_g of the markers; 0: equal to radius
  double density = 2.5;                            // rho_p / rho_f (rho_f = 1)
  int type = 0;
  SphereMotion motion = SphereMotion::Free;
};

struct SuspensionConfig {
  lbm::LatticeConfig lattice{};                    // with_force is forced on
  std::array<double, 3> body_force{0.0, 0.0, 0.0}; // force density on the fluid (e.g. a pressure gradient)
  Eigen::Vector3d gravity{0.0, 0.0, 0.0};          // acceleration acting on the spheres (with buoyancy)
  // immersed boundary
  ibm::Kernel kernel = ibm::Kernel::Roma3;
  double marker_spacing = 0.7;    // the paper's surface point spacing, in dx
  int forcing_iterations = 3;     // multi-direct forcing sweeps per step
  double forcing_tolerance = 0.0; // stop the sweeps earlier once the max no-slip error is below
  // particles
  particles::CollisionModel collision{1.0, 0.1}; // the paper: e = 1, mu = 0.1
  bool lubrication = true;
  // Near-contact model (particles/near_contact.hpp): "paper" (Eq. 4, s0 and s1) or "exact" (the
  // exact solutions minus what the grid resolves: its leak delta and excess thickness eps; saturated
  // at s1).
  particles::LubricationModel lubrication_model = particles::LubricationModel::Exact;
  double lubrication_s0_over_a = 0.2;        // paper: s0 = 0.2 a0
  double lubrication_s1_over_a = 2e-4;       // paper: s1 = 2e-4 a0
  double lubrication_reference_radius = 0.0; // a0 (0: the smallest sphere radius, the paper's a0)
  // exact model: its constants (leak delta, excess thickness eps against sqrt(nu dt)); the defaults
  // are the fit of validation/near_contact/fit.txt
  particles::NearContactParams lubrication_exact = {};
  ParticleIntegrator integrator = ParticleIntegrator::InternalMomentum;
};

struct StepReport {
  ibm::NoSlipError no_slip;
  int forcing_iterations = 0;
  particles::StepStats events;
};

class Suspension {
public:
  // Throws InputError if a sphere overlaps a wall or another sphere (naming both), if a radius is
  // not positive, or if the lattice configuration is invalid (the lbm message).
  Suspension(const SuspensionConfig& cfg, const std::vector<SphereInit>& spheres);

  // One time step of the coupled system; throws NumericalError on a non-finite sphere state.
  const StepReport& step();
  long long time() const { return time_; }

  const SuspensionConfig& config() const { return cfg_; }
  lbm::Lattice<double>& lattice() { return *lattice_; }
  const lbm::Lattice<double>& lattice() const { return *lattice_; }
  const particles::SphereSet& spheres() const { return spheres_; }
  const std::vector<SphereInit>& sphere_init() const { return init_; }
  // Per sphere, lattice units, of the last step: hydrodynamic force and torque from the IB (the
  // reaction of the marker forces, internal fluid included), lubrication force.
  const std::vector<Eigen::Vector3d>& ib_force() const { return ib_force_; }
  const std::vector<Eigen::Vector3d>& ib_torque() const { return ib_torque_; }
  const std::vector<Eigen::Vector3d>& lubrication_force() const { return lub_force_; }
  // Momentum and angular momentum (about the centre) of the fluid inside each sphere.
  const std::vector<Eigen::Vector3d>& internal_momentum() const { return internal_p_; }
  const StepReport& last_report() const { return report_; }
  std::size_t marker_count() const { return markers_.size(); }
  double fluid_viscosity() const { return lbm::viscosity_from_tau(cfg_.lattice.collision.tau); }
  Timers& timers() { return timers_; }
  const Timers& timers() const { return timers_; }
  // Fills the lattice's velocity field everywhere from the current populations (for output).
  void update_velocity_field();

private:
  void fluid_substep();
  void ibm_substep();
  void particles_substep();
  void mark_supports();
  void measure_internal_momentum();

  SuspensionConfig cfg_;
  std::vector<SphereInit> init_;
  std::unique_ptr<lbm::Lattice<double>> lattice_;
  particles::Box box_;
  particles::SphereSet spheres_;
  std::unique_ptr<particles::HardSphereEvents> events_;
  std::unique_ptr<particles::ImplicitLubrication> lubrication_;
  ibm::RigidBodies bodies_;
  ibm::MarkerSet markers_;
  ibm::SpreadPlan plan_;
  ibm::BodyLoads loads_;
  std::vector<std::uint8_t> mask_;         // cells whose velocity the IB reads this step
  std::vector<std::array<int, 6>> marked_; // boxes marked in mask_ (lo, hi per axis), for clearing
  std::vector<Eigen::Vector3d> ib_force_, ib_torque_, lub_force_;
  std::vector<Eigen::Vector3d> internal_dp_, internal_dl_; // P^n - P^{n-1}, L^n - L^{n-1}
  particles::PreviousVelocities previous_;                 // U^{n-1}, W^{n-1}
  std::vector<Eigen::Vector3d> internal_p_, internal_l_, prev_internal_p_, prev_internal_l_; // P, L
  bool have_internal_ = false;
  StepReport report_;
  Timers timers_;
  Timers::Id t_fluid_, t_ibm_, t_particles_;
  long long time_ = 0;
};

} // namespace lbmix::coupling
