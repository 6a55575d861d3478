#pragma once
// The state of the coupled system (design.md "One time step: state, stages, driver"): the fluid,
// the spheres with what their velocity update remembers between steps, and a set of immersed-
// boundary (IB) bodies, each with a kinematics source. Everything the next step reads lives
// here or in a stage's own checkpointed state (TimeStep::save), so a checkpoint of the two is a
// bitwise restart.
//
// Indices. Spheres and bodies are addressed by LOCAL indices into the arrays below; each also has
// a global id (sphere_id, IbBodyInfo::id) that output and checkpoints carry. No stage assumes that
// body i is sphere i (the body of sphere k is sphere_body[k], the sphere of a body is
// IbBodyInfo::sphere), nor that the local arrays hold all spheres of the run: a later domain
// decomposition keeps the arrays per rank and the ids global.
//
// Units: lattice units throughout (dx = dt = 1, rho_f = 1).
#include "ibm/block_forcing.hpp"
#include "ibm/direct_forcing.hpp"
#include "ibm/kernel.hpp"
#include "ibm/markers.hpp"
#include "ibm/rigid_bodies.hpp"
#include "lbm/lattice.hpp"
#include "particles/body_contact.hpp"
#include "particles/box.hpp"
#include "particles/collision_model.hpp"
#include "particles/near_contact.hpp"
#include "particles/sphere_set.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace lbmix::coupling {

// How a sphere moves: free (Newton's equations with the hydrodynamic, gravity, lubrication and
// collision forces), fixed (at rest), driven (prescribed constant velocity and angular velocity).
// Fixed and driven spheres are immobile particles (infinite mass) for collisions.
enum class SphereMotion { Free, Fixed, Driven };
// Codes of SphereMotion in output files (documented in the README's output section).
int motion_code(SphereMotion m);

// Velocity update of free spheres (step/stages.hpp, particle stage).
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
  std::int64_t id = -1; // global id; -1: the index in the list given to make_state
};

// Physics of the coupled step (the fluid's lattice configuration included).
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
  double lubrication_s0_over_a = 0.2;        // paper: s0 = 0.2 a0
  double lubrication_s1_over_a = 2e-4;       // paper: s1 = 2e-4 a0
  double lubrication_reference_radius = 0.0; // a0 (0: the smallest sphere radius, the paper's a0)
  // Near-contact model (particles/near_contact.hpp): "paper" (Eq. 4, s0 and s1) or "exact" (the
  // exact solutions minus what the grid resolves: its leak delta and excess thickness eps; saturated
  // at s1).
  particles::LubricationModel lubrication_model = particles::LubricationModel::Exact;
  // exact model: its constants (leak delta, excess thickness eps against sqrt(nu dt)); the defaults
  // are the fit of validation/near_contact/fit.txt
  particles::NearContactParams lubrication_exact = {};
  ParticleIntegrator integrator = ParticleIntegrator::InternalMomentum;
};

// Where an IB body's pose and velocity come from.
enum class BodyKinematics {
  Sphere,   // a sphere of the particle set (free, fixed or driven as the sphere's motion says)
  Fixed,    // at rest at its initial pose
  Driven,   // prescribed constant velocity and angular velocity (about its centre)
  Rotating, // prescribed rotation about a fixed axis through its centre: the impeller
};

// The signed distance, outward normal and surface velocity of a body at a lab-frame point, given
// the body's current pose in `bodies` (used for sphere-body contacts, the paper's impeller rule).
using SurfaceQuery = std::function<particles::BodySurfacePoint(
    const ibm::RigidBodies& bodies, std::size_t body, const Eigen::Vector3d& point)>;

// A body that is not a sphere (the impeller): its marker template (body frame), kinematics and,
// if spheres may touch it, its surface for the contact rule.
struct BodyInit {
  std::string name = "body";
  ibm::MarkerTemplate markers;
  BodyKinematics kinematics = BodyKinematics::Fixed;
  Eigen::Vector3d centre{0.0, 0.0, 0.0};
  ibm::Mat3 orientation = ibm::identity_rotation(); // body frame -> lab frame at t = 0
  Eigen::Vector3d velocity{0.0, 0.0, 0.0};          // Driven
  Eigen::Vector3d angular_velocity{0.0, 0.0, 0.0};  // Driven; Rotating: the (constant) Omega
  SurfaceQuery surface;                             // empty: no sphere contacts
  std::int64_t id = -1;                             // global id; -1: its body index
};

struct IbBodyInfo {
  std::string name;
  BodyKinematics kinematics = BodyKinematics::Sphere;
  std::size_t sphere = 0; // kinematics == Sphere: local index of the sphere
  std::int64_t id = 0;    // global id
  // Fixed / Driven / Rotating: the pose at t = 0 and the prescribed velocities.
  Eigen::Vector3d centre0{0.0, 0.0, 0.0};
  ibm::Mat3 orientation0 = ibm::identity_rotation();
  Eigen::Vector3d velocity{0.0, 0.0, 0.0};
  Eigen::Vector3d angular_velocity{0.0, 0.0, 0.0};
};

// Cells whose velocity the IB reads in a step and where its force lives (reset next step).
// Spheres: the nodes within h per axis of a point of the ball of radius a_g around the centre (h
// the kernel's half width: every stencil node of a marker on the radius a_g, whatever its place on
// that sphere; the ball's inner points add only nodes the next set holds anyway for a_g < a + 1/2)
// and the nodes within a + 1/2 of the centre (where the internal-fluid weight
// phi = clamp(a + 1/2 - r, 0, 1) is not zero), inside the support box (the sphere, the kernel's half
// width and one node per axis, which is the dense block of its forcing); stored as row runs
// (SupportShape). `sphere_ball` bounds it: the ball of radius max(a + 1/2, a_g + h sqrt(3)). Other
// bodies: the stencil cells of their markers.
struct IbSupportCells {
  std::vector<std::array<int, 6>> sphere_box;     // per sphere (local index): lo, hi per axis (unwrapped)
  std::vector<std::array<double, 4>> sphere_ball; // per sphere: the centre and a bounding radius
  std::vector<ibm::BlockRun> runs;                // the supports' row runs, sphere after sphere
  std::vector<std::size_t> run_begin;             // runs of sphere i: [run_begin[i], run_begin[i + 1])
  std::vector<std::size_t> body_cells;            // cells marked for non-sphere bodies
  // The box of the non-sphere bodies' stencils (lo, hi per axis; hi < lo when there are none):
  // where their forcing's block lies. Unwrapped, as a sphere's box (from the stencils' unwrapped
  // first nodes: it may cross a periodic face), clamped to [0, n) on a wall axis and on a periodic
  // axis it spans.
  std::array<int, 6> body_box{0, -1, 0, -1, 0, -1};
};
// The supports of the last IB forcing (where its force lives), and the mask: one byte per lattice
// cell, bit 1 set on the supports of the last forcing, or, once the fluid stage has planned the
// coming forcing (`planned_step` = the step being done), on those of `next`; bit 2 then on the
// last forcing's supports until their force is reset (by the fluid step that uses it, or by the
// forcing's adopting the plan); bit 4 with bit 1 on the non-sphere bodies' stencil cells (also
// those in a sphere's support): the cells their block forcing gathers and scatters.
struct IbSupports : IbSupportCells {
  std::vector<std::uint8_t> mask;
  IbSupportCells next;
  long long planned_step = -1;
  bool next_marked = false; // the mask marks `next` (planned, not adopted yet)
  bool force_reset = false; // the last forcing's force is reset already (bit 2 cleared)
  // Scratch of the planning: per thread, the runs of the spheres it took and the other bodies' cells
  // in its slab; per sphere, the thread that took it and where its runs begin there. Each thread's
  // vectors on a cache line of their own: the threads append to them at once, and vectors side by
  // side would share the line of their end pointers (false sharing: a third of the runs' time).
  struct alignas(64) ThreadScratch {
    std::vector<ibm::BlockRun> runs;
    std::vector<std::size_t> cells;
  };
  std::vector<ThreadScratch> thread_scratch;
  std::vector<std::uint32_t> run_thread;
  std::vector<std::size_t> run_local;
};

// A sphere's support shape, its box and its row runs: ibm::SupportShape, ibm::support_box and
// ibm::support_runs (ibm/block_forcing.hpp; the runs in z, y, x order, see IbSupports).
using ibm::support_box;
using ibm::support_runs;
using ibm::SupportShape;

// A body spheres can touch, with the per-sphere contact state of the paper's rule.
struct ContactBody {
  std::size_t body = 0;
  SurfaceQuery surface;
  particles::BodyContact contact;
};

struct SystemState {
  SuspensionConfig config;
  std::unique_ptr<lbm::Lattice<double>> fluid;
  particles::Box box; // the particles' box: wall planes at -1/2 and n - 1/2, periodic axes

  // Spheres, and per sphere (local index):
  particles::SphereSet spheres;
  std::vector<SphereMotion> motion;
  std::vector<double> input_radius;    // a_g of the markers
  std::vector<std::int64_t> sphere_id; // global id
  std::vector<std::size_t> sphere_body;
  // what the velocity update remembers: U^{n-1}, W^{n-1} (split derivative) and the momentum and
  // angular momentum of the fluid inside the sphere at this and the previous step (internal
  // momentum, Breugem 2012)
  std::vector<Eigen::Vector3d> prev_velocity, prev_omega;
  std::vector<Eigen::Vector3d> internal_p, internal_l, prev_internal_p, prev_internal_l;
  bool have_internal = false;
  // loads of the last step: IB force and torque (reaction of the marker forces, internal fluid
  // included) and lubrication force
  std::vector<Eigen::Vector3d> ib_force, ib_torque, lub_force;

  // IB bodies (spheres first, in sphere order, then the others), their markers and loads.
  ibm::RigidBodies bodies;
  std::vector<IbBodyInfo> body_info;
  // The markers of every body, posed at the set-up and at a restore; each step the forcing poses and
  // forces the non-sphere bodies' here, and each sphere's on its thread's own scratch set (which
  // stays in cache), so the spheres' entries keep their set-up values.
  ibm::MarkerSet markers;
  ibm::BodyLoads loads;
  long long sphere_loads_step = -1; // the step whose IB forcing took the spheres' loads into `loads`
  IbSupports supports;
  std::vector<ContactBody> contacts;

  long long step = 0; // time steps done

  double viscosity() const { return lbm::viscosity_from_tau(config.lattice.collision.tau); }
  std::size_t body_count() const { return bodies.size(); }
};

// Builds the state at t = 0 (fluid at rest at rho = 1, spheres and bodies as given, poses set).
// Checks everything before allocating the fluid and throws InputError naming the problem: a
// sphere overlapping a wall or another sphere (naming both), a radius or density that is not
// positive, a sphere that does not fit a periodic length, an invalid lattice configuration, a
// marker spacing or forcing sweep count out of range, and a memory estimate above what the
// machine has (estimate_memory_bytes).
SystemState make_state(const SuspensionConfig& cfg, const std::vector<SphereInit>& spheres,
                       std::vector<BodyInit> bodies = {});

// The memory a state of this configuration needs (fluid, IB masks and markers, spheres), bytes.
double estimate_memory_bytes(const SuspensionConfig& cfg, std::size_t spheres, std::size_t markers);
// The memory this machine can give a process (MemAvailable, or physical memory), bytes.
double available_memory_bytes();
// Throws InputError naming the estimate, the size and the available memory if a state of this
// configuration would need more than 90 % of the available memory. make_state calls it; scenarios
// call it earlier, before work such as a radius calibration.
void check_memory(const SuspensionConfig& cfg, std::size_t spheres, std::size_t markers);

// Sets every body's pose and velocity from its kinematics source at time `time` (steps; spheres:
// from the particle set as it is). Called by make_state (time 0) and by the body-kinematics stage
// (the time at the end of the step).
void update_body_poses(SystemState& s, long long time);

// The fluid velocity in the whole box from the current populations (for output and checks).
void update_velocity_field(SystemState& s);

// Sphere i's support shape (IbSupportCells) around `centre` (the centre it is planned at), with a
// margin of 1e-9 against the rounding of the markers' poses; and the radius of the ball that
// bounds it up to those margins (IbSupportCells::sphere_ball; the overlap test of the forcing's
// waits adds a cell to it).
SupportShape sphere_support(const SystemState& s, std::size_t i, const std::array<double, 3>& centre);
double sphere_support_bound(const SystemState& s, std::size_t i);

} // namespace lbmix::coupling
