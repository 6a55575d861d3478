// The system state and the staged step (step/): the stage order and listing, body kinematics from
// time, the internal-fluid momentum (a sphere whose support spans a whole periodic axis; spheres
// across periodic faces, against a sum over every cell), the forcing without the fluid stage before
// it, the same bits for any thread count with overlapping supports, and the memory estimate's
// refusal.
#include "coupling/errors.hpp"
#include "coupling/step/stages.hpp"

#include "ibm/direct_forcing.hpp"
#include "ibm/kernel.hpp"
#include "ibm/sphere_surface.hpp"
#include "ibm/transfer.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <limits>
#include <memory>
#include <numbers>
#include <omp.h>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace lbmix::coupling {
namespace {

SuspensionConfig periodic(int n, double tau = 1.0) {
  SuspensionConfig c;
  c.lattice.size = {n, n, n};
  c.lattice.boundaries = lbm::Boundaries::all_periodic();
  c.lattice.collision.tau = tau;
  return c;
}

// Uniform numbers in [0, 1) from a fixed LCG: the same cases on every platform.
struct Lcg {
  std::uint64_t seed;
  double operator()() {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return double(seed >> 11) * 0x1.0p-53;
  }
};

// The distance from x to the nearest of `spheres`' centres, by the minimum image along the first
// `periodic_axes` axes of a cubic box of side L (infinity without spheres).
double nearest(const std::vector<SphereInit>& spheres, const Eigen::Vector3d& x, double L,
               int periodic_axes) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& o : spheres) {
    Eigen::Vector3d d = x - o.position;
    for (int a = 0; a < periodic_axes; ++a)
      d[a] -= L * std::round(d[a] / L);
    best = std::min(best, d.norm());
  }
  return best;
}

// A rod of 9 markers 4 long along y about (12, 12, 12), rotating about z at `omega`.
BodyInit rotating_paddle(double omega) {
  BodyInit paddle;
  paddle.name = "paddle";
  for (int k = -4; k <= 4; ++k)
    paddle.markers.add({0.0, 0.5 * k, 0.0}, 0.5);
  paddle.kinematics = BodyKinematics::Rotating;
  paddle.centre = {12.0, 12.0, 12.0};
  paddle.angular_velocity = {0.0, 0.0, omega};
  return paddle;
}

TEST(TimeStep, StagesRunInTheDocumentedOrderAndAreListed) {
  auto state = make_state(periodic(16), {});
  auto step = make_coupled_step(state);
  ASSERT_EQ(step.size(), 5u);
  const char* names[] = {"fluid", "ib_forcing", "body_loads", "particles", "body_kinematics"};
  for (std::size_t i = 0; i < 5; ++i)
    EXPECT_EQ(step.stage(i).info().name, names[i]);
  std::ostringstream os;
  step.describe(os);
  for (const char* n : names)
    EXPECT_NE(os.str().find(n), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("reads:"), std::string::npos);
  EXPECT_NE(os.str().find("writes:"), std::string::npos);
  step.advance(state);
  step.advance(state);
  EXPECT_EQ(state.step, 2);
  EXPECT_EQ(state.fluid->time(), 2);
  EXPECT_EQ(step.timers().calls(0), 2);
}

TEST(BodyKinematics, RotatingBodyPoseFollowsTheTime) {
  BodyInit b;
  b.name = "paddle";
  b.markers.add({3.0, 0.0, 0.0}, 1.0);
  b.kinematics = BodyKinematics::Rotating;
  b.centre = {8.0, 8.0, 8.0};
  b.angular_velocity = {0.0, 0.0, -0.01}; // clockwise seen from +z
  auto state = make_state(periodic(16), {}, {b});
  auto step = make_coupled_step(state);
  ASSERT_EQ(state.body_count(), 1u);
  for (int k = 0; k < 25; ++k)
    step.advance(state);
  // After 25 steps the pose is the one at t = 25: angle -0.25 about z, from the time itself.
  const auto& r = state.bodies.rotation[0];
  EXPECT_NEAR(r[0], std::cos(0.25), 1e-15);
  EXPECT_NEAR(r[3], -std::sin(0.25), 1e-15); // R e_x = (cos, -sin, 0)
  EXPECT_EQ(state.bodies.centre[0][0], 8.0);
  EXPECT_EQ(state.bodies.omega[2][0], -0.01);
  // The impeller's torque is a body load like any other (nonzero once the fluid is stirred).
  EXPECT_TRUE(std::isfinite(state.loads.torque[2][0]));
  EXPECT_NE(state.loads.torque[2][0], 0.0);
}

TEST(BodyLoads, InternalMomentumUsesTheMinimumImageWhenTheSupportSpansThePeriod) {
  // A sphere of radius 4 in a 12^3 periodic box: its support box (radius + kernel reach + 1 = 6.5
  // each side) is wider than the box and clamped to it. In a fluid moving uniformly with the
  // sphere, the internal momentum is U times the volume of the weight phi = clamp(a + 1/2 - r, 0, 1),
  // (4 pi/3)(a^3 + a/4) (its linear ramp across the surface). The sphere sits across the periodic
  // faces, so that a third of it lies in the box's far side: without the minimum image those cells
  // would be dropped.
  const double U = 0.01;
  SphereInit s;
  s.position = {0.7, 11.2, 5.3};
  s.radius = s.input_radius = 4.0;
  s.velocity = {U, 0.0, 0.0};
  s.density = 2.0;
  auto state = make_state(periodic(12), {s});
  state.fluid->initialise([&](int, int, int) { return lbm::Macroscopic<double>{1.0, {U, 0.0, 0.0}}; });
  auto step = make_coupled_step(state);
  step.advance(state);
  const double volume = 4.0 / 3.0 * std::numbers::pi * (64.0 + 1.0);
  EXPECT_NEAR(state.internal_p[0][0] / (U * volume), 1.0, 0.003); // the grid sum of phi, to O(dx^2 / a^2)
  EXPECT_NEAR(state.internal_p[0][1], 0.0, 1e-3 * U * volume);
}

TEST(BodyLoads, InternalMomentumIsTheWeightedSumOverEveryCellOfTheSphere) {
  // Spheres inside a periodic box and across its faces and a corner (support boxes that cross a
  // periodic face without spanning the axis), in a fluid with a velocity that varies from cell to
  // cell: P and L equal the sums of phi u and phi r x u over every cell of the lattice (r the
  // minimum image from the centre), taken here cell by cell over the whole box from the velocity
  // the stage read. Only the order of the sums differs: a relative 1e-12 of the sums of |terms|.
  const int n = 24;
  std::vector<SphereInit> init;
  for (const auto& p : {std::array<double, 3>{11.3, 12.6, 10.9}, std::array<double, 3>{0.4, 12.2, 23.1},
                        std::array<double, 3>{23.6, 0.3, 0.8}}) {
    SphereInit s;
    s.position = {p[0], p[1], p[2]};
    s.radius = s.input_radius = 3.7;
    s.velocity = {0.001, -0.002, 0.0005};
    s.density = 2.0;
    init.push_back(s);
  }
  auto state = make_state(periodic(n), init);
  state.fluid->initialise([&](int x, int y, int z) {
    return lbm::Macroscopic<double>{1.0,
                                    {0.01 * std::sin(0.3 * y + 0.1 * z), 0.008 * std::cos(0.2 * x - 0.4 * z),
                                     0.005 * std::sin(0.5 * x + 0.3 * y)}};
  });
  auto step = make_coupled_step(state);
  step.advance(state);
  const auto& lat = *state.fluid;
  for (std::size_t i = 0; i < init.size(); ++i) {
    // The centre the stage measured from: the one the supports were planned at (the particle stage
    // has moved the sphere since).
    const auto& ball = state.supports.sphere_ball[i];
    const Eigen::Vector3d c(ball[0], ball[1], ball[2]);
    const double a = state.spheres.radius[i];
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero(), Pabs = P, Labs = L;
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          Eigen::Vector3d r(x - c[0], y - c[1], z - c[2]);
          for (int ax = 0; ax < 3; ++ax)
            r[ax] -= n * std::round(r[ax] / n);
          const double phi = std::clamp(a + 0.5 - r.norm(), 0.0, 1.0);
          const std::size_t idx = lat.index(x, y, z);
          const Eigen::Vector3d u(lat.velocity(0)[idx], lat.velocity(1)[idx], lat.velocity(2)[idx]);
          P += phi * u;
          L += phi * r.cross(u);
          Pabs += phi * u.cwiseAbs();
          Labs += phi * r.cwiseAbs().norm() * u.norm() * Eigen::Vector3d::Ones();
        }
    for (int ax = 0; ax < 3; ++ax) {
      EXPECT_NEAR(state.internal_p[i][ax], P[ax], 1e-12 * Pabs[ax]) << "sphere " << i << " axis " << ax;
      EXPECT_NEAR(state.internal_l[i][ax], L[ax], 1e-12 * Labs[ax]) << "sphere " << i << " axis " << ax;
    }
  }
}

// The force field, the velocity in the supports and the spheres' motion of two states, to the bit.
void expect_same_state(const SystemState& a, const SystemState& b, const std::string& what) {
  for (int ax = 0; ax < 3; ++ax)
    for (std::size_t i = 0; i < a.fluid->cells(); ++i) {
      ASSERT_EQ(a.fluid->force(ax)[i], b.fluid->force(ax)[i]) << what << ": force " << ax << " cell " << i;
      if (a.supports.mask[i]) {
        ASSERT_EQ(a.fluid->velocity(ax)[i], b.fluid->velocity(ax)[i])
            << what << ": velocity " << ax << " cell " << i;
      }
    }
  for (std::size_t i = 0; i < a.spheres.size(); ++i) {
    EXPECT_EQ(a.spheres.position[i], b.spheres.position[i]) << what << ": sphere " << i;
    EXPECT_EQ(a.spheres.velocity[i], b.spheres.velocity[i]) << what << ": sphere " << i;
  }
}

// The fluid step without the u* sampling: the forcing stage then plans and samples itself.
class PlainFluidStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }
  void run(SystemState& s, StepReport&) override { s.fluid->step(); }

private:
  StageInfo info_{"fluid", "fluid", "populations", "populations"};
};

// Two spheres whose supports overlap, one of them inside the stencils of a rotating paddle (forced
// before the spheres, by the global forcing onto the grid), in a body force: a periodic 24^3 box.
SystemState overlapping_spheres_and_paddle() {
  auto c = periodic(24, 0.8);
  c.body_force = {2e-6, -1e-6, 3e-6};
  std::vector<SphereInit> spheres(2);
  spheres[0].position = {15.2, 12.3, 11.8};
  spheres[1].position = {15.6, 12.1, 18.4}; // 6.6 apart: supports of radius a + 1.5 sqrt(3) = 5.6 overlap
  for (auto& sp : spheres) {
    sp.radius = sp.input_radius = 3.0;
    sp.density = 1.5;
  }
  return make_state(c, spheres, {rotating_paddle(0.004)}); // x = 12 at t = 0: 3.2 from sphere 0
}

// The stages `first`, then the coupled step's stages after its fluid stage (forcing, body loads,
// particles, body kinematics) for `s`.
TimeStep fluid_stages_then_the_rest(std::vector<std::unique_ptr<Stage>> first, const SystemState& s) {
  TimeStep step;
  for (auto& stage : first)
    step.add(std::move(stage));
  step.add(make_ib_forcing_stage());
  step.add(make_body_loads_stage());
  step.add(make_particle_stage(s));
  step.add(make_body_kinematics_stage());
  return step;
}

// Advances a with step_a and b with step_b side by side, `steps` times, expecting the same state
// after each step.
void expect_same_steps(SystemState& a, TimeStep& step_a, SystemState& b, TimeStep& step_b, int steps) {
  for (int k = 0; k < steps; ++k) {
    step_a.advance(a);
    step_b.advance(b);
    expect_same_state(a, b, "step " + std::to_string(k));
  }
}

template <class... S>
std::vector<std::unique_ptr<Stage>> stages(std::unique_ptr<S>... s) {
  std::vector<std::unique_ptr<Stage>> v;
  (v.push_back(std::move(s)), ...);
  return v;
}

TEST(IbForcing, WithoutTheFluidStageBeforeItPlansAndSamplesTheSameValues) {
  // The coupled step plans the supports and samples u* inside the fluid step; a stage list without
  // the fluid stage leaves the forcing to plan, reset and sample itself: the same values, to the bit
  // (stages.hpp), in the case above.
  auto a = overlapping_spheres_and_paddle();
  auto b = overlapping_spheres_and_paddle();
  auto step_a = make_coupled_step(a);
  auto step_b = fluid_stages_then_the_rest(stages(std::make_unique<PlainFluidStage>()), b);
  expect_same_steps(a, step_a, b, step_b, 6);
  EXPECT_NE(a.loads.torque[2][2], 0.0); // the paddle stirs
  EXPECT_NE(a.spheres.velocity[0], Eigen::Vector3d::Zero());
}

// Sets the force density of every cell to the body force: no IB force left anywhere.
class BodyForceOnlyStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }
  void run(SystemState& s, StepReport&) override {
    for (int a = 0; a < 3; ++a)
      std::fill(s.fluid->force(a), s.fluid->force(a) + s.fluid->cells(), s.config.body_force[std::size_t(a)]);
  }

private:
  StageInfo info_{"body_force_only", "fluid", "", "force density"};
};

TEST(BodyLoads, TheSpheresLoadsNeedThisStepsForcing) {
  // The forcing takes each sphere's load from its markers while they are in cache (the marker set
  // keeps the spheres' set-up poses only): a stage list with body loads but no forcing before them
  // is refused, naming what it lacks, instead of handing the particles stale loads.
  auto st = overlapping_spheres_and_paddle();
  TimeStep step;
  step.add(make_fluid_stage());
  step.add(make_body_loads_stage());
  try {
    step.advance(st);
    ADD_FAILURE() << "body loads without the forcing ran";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("ib_forcing stage before body_loads"), std::string::npos)
        << e.what();
  }
  // With the forcing before them, the loads are the sums over the markers as posed and forced
  // (the paddle's from the marker set, the spheres' from their scratch sets): nonzero.
  auto ok = overlapping_spheres_and_paddle();
  TimeStep full = make_coupled_step(ok);
  full.advance(ok);
  for (std::size_t i = 0; i < ok.spheres.size(); ++i)
    EXPECT_GT(ok.ib_force[i].norm(), 0.0) << "sphere " << i;
}

TEST(IbForcing, ASecondFluidStageBeforeTheForcingRunsWithTheBodyForceAlone) {
  // A forcing's force acts in the one fluid step after it: with two fluid stages before the forcing,
  // the second collides with the body force alone (stages.hpp): the same bits as the stage list
  // that clears the force everywhere between the two, in the case above.
  auto a = overlapping_spheres_and_paddle();
  auto b = overlapping_spheres_and_paddle();
  auto step_a = fluid_stages_then_the_rest(stages(make_fluid_stage(), make_fluid_stage()), a);
  auto step_b = fluid_stages_then_the_rest(
      stages(make_fluid_stage(), std::make_unique<BodyForceOnlyStage>(), make_fluid_stage()), b);
  expect_same_steps(a, step_a, b, step_b, 4);
  EXPECT_NE(a.spheres.velocity[0], Eigen::Vector3d::Zero());
}

TEST(IbForcing, TheMaskMarksExactlyTheSupportsInAnyStageOrder) {
  // After every step the mask's support bit marks exactly the cells of the supports it names (the
  // current ones, or the plan of a fluid stage not adopted yet), no reset bit is left and no IB force
  // outside the supports: the coupled step; the forcing first and the fluid stage last (the forcing
  // then replans over a plan not adopted); two fluid stages before the forcing, the spheres moved
  // between them. A sphere driven across the cells, a settling one and a rotating paddle, whose
  // supports move.
  auto c = periodic(24, 0.8);
  c.gravity = {0.0, 0.0, -4e-4};
  std::vector<SphereInit> spheres(2);
  spheres[0].position = {15.2, 12.3, 11.8};
  spheres[1].position = {15.6, 12.1, 18.4};
  for (auto& sp : spheres) {
    sp.radius = sp.input_radius = 3.0;
    sp.density = 3.0;
  }
  spheres[0].motion = SphereMotion::Driven;
  spheres[0].velocity = {0.15, 0.07, 0.0};
  const BodyInit paddle = rotating_paddle(0.05);
  for (int order = 0; order < 4; ++order) {
    auto st = make_state(c, spheres, {paddle});
    TimeStep step;
    if (order == 0) {
      step = make_coupled_step(st);
    } else if (order == 1) {
      step.add(make_ib_forcing_stage());
      step.add(make_body_loads_stage());
      step.add(make_particle_stage(st));
      step.add(make_body_kinematics_stage());
      step.add(make_fluid_stage());
    } else if (order == 2) {
      step = fluid_stages_then_the_rest(stages(make_fluid_stage(), make_fluid_stage()), st);
    } else {
      step.add(make_fluid_stage());
      step.add(make_particle_stage(st));
      step.add(make_fluid_stage());
      step.add(make_ib_forcing_stage());
      step.add(make_body_loads_stage());
      step.add(make_body_kinematics_stage());
    }
    for (int k = 0; k < 8; ++k) {
      step.advance(st);
      const auto& sup = st.supports;
      const IbSupportCells& named = sup.next_marked ? sup.next : static_cast<const IbSupportCells&>(sup);
      std::vector<std::uint8_t> want(st.fluid->cells(), 0);
      for (const auto& r : named.runs)
        for (std::uint32_t q = 0; q < r.count; ++q)
          want[r.cell + q] = 1;
      for (const auto idx : named.body_cells)
        want[idx] = 1;
      // A cell outside every support holds the body force alone.
      std::size_t wrong = 0, reset_left = 0, force_left = 0;
      for (std::size_t i = 0; i < want.size(); ++i) {
        wrong += (sup.mask[i] & 1) != want[i];
        reset_left += (sup.mask[i] & 2) != 0;
        if (!(sup.mask[i] & 1))
          for (int a = 0; a < 3; ++a)
            force_left += st.fluid->force(a)[i] != st.config.body_force[std::size_t(a)];
      }
      EXPECT_EQ(wrong, 0u) << "order " << order << ", step " << k;
      EXPECT_EQ(reset_left, 0u) << "order " << order << ", step " << k;
      EXPECT_EQ(force_left, 0u) << "order " << order << ", step " << k;
    }
    EXPECT_GT(st.spheres.position[0][0], spheres[0].position[0] + 1.0) << "order " << order;
  }
}

TEST(IbForcing, TheOtherBodiesOnTheirBlockEqualTheGlobalForcing) {
  // The non-sphere bodies are forced on one dense block of their stencils' box (as a sphere): the
  // same sweeps over all their markers at once as the global forcing onto the grid, round-off
  // apart. In a periodic box: a paddle inside it, one across the periodic x faces (its box then
  // spans the axis), one across the y and z faces, one wholly beyond the x+ face (its markers'
  // coordinates unwrapped, its box too); in a box with walls on x and z, a paddle within a node of
  // the x- and z+ walls. Two steps each (the marks of the first cleared by the second); the global
  // forcing run on a copy of the grid and the markers as the fluid stage left them.
  struct Case {
    Eigen::Vector3d centre;
    bool walls;
  };
  const Case cases[] = {{{12.0, 12.0, 12.0}, false},
                        {{0.3, 12.0, 12.0}, false},
                        {{12.0, 23.6, 0.4}, false},
                        {{36.2, 11.7, 12.4}, false},
                        {{0.6, 12.0, 22.7}, true}};
  for (const Case& cs : cases) {
    auto c = periodic(24, 0.8);
    if (cs.walls) {
      for (const auto f : {lbm::XMinus, lbm::XPlus, lbm::ZMinus, lbm::ZPlus})
        c.lattice.boundaries.faces[f].type = lbm::FaceType::Wall;
    }
    c.body_force = {2e-6, -1e-6, 3e-6};
    BodyInit paddle = rotating_paddle(0.01);
    paddle.centre = cs.centre;
    if (cs.walls) // along y, so that it stays a node from the x and z walls while it turns a little
      paddle.angular_velocity = {0.0, 0.002, 0.0};
    auto st = make_state(c, {}, {paddle});
    auto fluid = make_fluid_stage();
    auto forcing = make_ib_forcing_stage();
    auto kinematics = make_body_kinematics_stage();
    const std::string where = "paddle at (" + std::to_string(cs.centre[0]) + ", " +
                              std::to_string(cs.centre[1]) + ", " + std::to_string(cs.centre[2]) + ")" +
                              (cs.walls ? " with walls" : "");
    for (int step = 0; step < 2; ++step) {
      StepReport rep;
      fluid->run(st, rep); // plans the supports and samples u* there
      auto& lat = *st.fluid;
      const std::size_t n = lat.cells();
      std::array<std::vector<double>, 3> u, f;
      for (int a = 0; a < 3; ++a) {
        u[a].assign(lat.velocity(a), lat.velocity(a) + n);
        f[a].assign(lat.force(a), lat.force(a) + n);
      }
      ibm::MarkerSet m = st.markers;
      forcing->run(st, rep);
      ibm::GridView<double> g;
      g.n = lat.size();
      for (int a = 0; a < 3; ++a) {
        g.periodic[std::size_t(a)] = c.lattice.boundaries.periodic(a);
        g.u[std::size_t(a)] = u[std::size_t(a)].data();
        g.force[std::size_t(a)] = f[std::size_t(a)].data();
      }
      ibm::ForcingConfig fc;
      fc.response = 1.0;
      fc.max_iterations = st.config.forcing_iterations;
      fc.tolerance = st.config.forcing_tolerance;
      fc.measure_final_error = true;
      ibm::SpreadPlan plan;
      plan.build(g.n, g.periodic, 1.0, st.config.kernel, m);
      const auto r = ibm::direct_forcing(g, plan, m, fc);
      double fmax = 0.0, dforce = 0.0;
      for (int a = 0; a < 3; ++a)
        for (std::size_t l = 0; l < m.size(); ++l) {
          fmax = std::max(fmax, std::abs(m.force[a][l]));
          dforce = std::max(dforce, std::abs(m.force[a][l] - st.markers.force[a][l]));
        }
      EXPECT_GT(fmax, 1e-7) << where << " is forced, step " << step;
      EXPECT_LE(dforce, 1e-12 * fmax) << where << ", step " << step;
      double umax = 0.0, du = 0.0, ffmax = 0.0, df = 0.0;
      for (int a = 0; a < 3; ++a)
        for (std::size_t i = 0; i < n; ++i) {
          umax = std::max(umax, std::abs(u[a][i]));
          du = std::max(du, std::abs(u[a][i] - lat.velocity(a)[i]));
          ffmax = std::max(ffmax, std::abs(f[a][i]));
          df = std::max(df, std::abs(f[a][i] - lat.force(a)[i]));
        }
      EXPECT_LE(du, 1e-12 * umax) << where << ", step " << step;
      EXPECT_LE(df, 1e-12 * ffmax) << where << ", step " << step;
      EXPECT_NEAR(rep.no_slip.max, r.final_error.max, 1e-12 * r.final_error.max)
          << where << ", step " << step;
      kinematics->run(st, rep);
      ++st.step;
    }
  }
}

TEST(IbForcing, OverlappingSupportsGiveTheSameBitsOnAnyNumberOfThreads) {
  // 150 spheres of a = 3 at random in a periodic 64^3 box (support boxes 12 or 13 wide: 4 colour
  // cells per axis, 8 cells of each colour): many pairs closer than the two support radii
  // (2 x 5.6), in neighbouring cells and across the periodic faces, so that spheres wait for the
  // overlapping ones before them in the forcing's order. 1, 2 and 3 threads: the same force field,
  // velocity in the supports and sphere motion, to the bit.
  auto c = periodic(64, 0.8);
  c.gravity = {0.0, 0.0, -2e-5};
  std::vector<SphereInit> spheres;
  Lcg uniform{12345};
  while (spheres.size() < 150) {
    SphereInit sp;
    sp.position = {64.0 * uniform(), 64.0 * uniform(), 64.0 * uniform()};
    sp.radius = sp.input_radius = 3.0;
    sp.density = 2.0;
    if (nearest(spheres, sp.position, 64.0, 3) > 7.0)
      spheres.push_back(sp);
  }
  int close = 0;
  for (std::size_t i = 0; i < spheres.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      Eigen::Vector3d d = spheres[i].position - spheres[j].position;
      for (int a = 0; a < 3; ++a)
        d[a] -= 64.0 * std::round(d[a] / 64.0);
      close += d.norm() < 2 * (3.0 + 1.5 * std::sqrt(3.0));
    }
  ASSERT_GT(close, 100);
  const int before = omp_get_max_threads();
  std::vector<SystemState> states;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    states.push_back(make_state(c, spheres));
    auto step = make_coupled_step(states.back());
    for (int k = 0; k < 8; ++k)
      step.advance(states.back());
  }
  omp_set_num_threads(before);
  const auto& a = states[0];
  for (std::size_t t = 1; t < states.size(); ++t) {
    expect_same_state(a, states[t], std::to_string(t + 1) + " threads");
  }
  EXPECT_NE(a.spheres.velocity[0], Eigen::Vector3d::Zero());
}

TEST(IbSupports, PlannedInParallelTheSameForAnyNumberOfThreads) {
  // The planning's parallel paths: the spheres' runs taken by the threads in chunks (20 spheres),
  // and the other bodies' stencil cells marked by each thread in its slab of planes (a plate of
  // 80 x 80 markers, more than the 4096 that make that loop parallel), in a 40^3 box periodic in x
  // and y with walls in z: the plate crosses the periodic y faces and its lowest markers lie within
  // the kernel's half width of the z- wall (their stencils moved inside by axis_stencil). 1, 2 and
  // 3 threads, 4 steps: the same mask, runs and other bodies' cells (as a set), and the mask's
  // support bit exactly on the runs and on every marker's stencil nodes (from axis_stencil itself);
  // the same force field and motion to the bit.
  auto c = periodic(40, 0.8);
  for (const auto f : {lbm::ZMinus, lbm::ZPlus})
    c.lattice.boundaries.faces[f].type = lbm::FaceType::Wall;
  c.gravity = {0.0, 0.0, -2e-5};
  BodyInit plate;
  plate.name = "plate";
  for (int i = 0; i < 80; ++i)
    for (int k = 0; k < 80; ++k)
      plate.markers.add({0.25 * i - 10.0, 0.0, 0.25 * k - 9.7}, 0.0625);
  plate.kinematics = BodyKinematics::Rotating;
  plate.centre = {20.0, 40.6, 10.0}; // (beyond the y+ face: unwrapped coordinates)
  plate.angular_velocity = {0.0, 0.0, 0.004};
  // Away from the plate (y 4-32); three whose support boxes (a + 2.5 either side) end on the first
  // plane of a thread's slab (z = 20 for 2 threads, 13 and 26 for 3), the others at random.
  std::vector<SphereInit> spheres;
  for (const double z : {14.6, 7.5, 20.5}) {
    SphereInit sp;
    sp.position = {6.0 + 1.1 * z, 8.0 + 0.9 * z, z};
    sp.radius = sp.input_radius = 2.5;
    sp.density = 2.0;
    spheres.push_back(sp);
  }
  Lcg uniform{4242};
  while (spheres.size() < 20) {
    SphereInit sp;
    sp.position = {40.0 * uniform(), 4.0 + 28.0 * uniform(), 4.0 + 32.0 * uniform()};
    sp.radius = sp.input_radius = 2.5;
    sp.density = 2.0;
    if (nearest(spheres, sp.position, 40.0, 2) > 6.0)
      spheres.push_back(sp);
  }
  const int before = omp_get_max_threads();
  std::vector<SystemState> states;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    states.push_back(make_state(c, spheres, {plate}));
    auto step = make_coupled_step(states.back());
    for (int k = 0; k < 4; ++k)
      step.advance(states.back());
    auto& st = states.back();
    // The support bit where the runs and the markers' stencils say, and nowhere else.
    std::vector<std::uint8_t> want(st.fluid->cells(), 0);
    for (const auto& r : st.supports.runs)
      for (std::uint32_t q = 0; q < r.count; ++q)
        want[r.cell + q] = 1;
    const auto n = st.fluid->size();
    const std::size_t m0 = st.bodies.marker_begin[st.spheres.size()];
    ASSERT_GE(st.markers.size() - m0, 6400u);
    const int w = ibm::kernel_width(st.config.kernel);
    for (std::size_t m = m0; m < st.markers.size(); ++m) {
      ibm::AxisStencil sx[3];
      for (int a = 0; a < 3; ++a)
        sx[a] = ibm::make_axis_stencil(st.config.kernel, st.markers.position[a][m], n[a],
                                       c.lattice.boundaries.periodic(a));
      for (int k = 0; k < w; ++k)
        for (int j = 0; j < w; ++j)
          for (int i = 0; i < w; ++i)
            want[st.fluid->index(sx[0].node[i], sx[1].node[j], sx[2].node[k])] = 1;
    }
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < want.size(); ++i)
      wrong += (st.supports.mask[i] & 1) != want[i];
    EXPECT_EQ(wrong, 0u) << threads << " threads";
    auto cells = st.supports.body_cells;
    std::sort(cells.begin(), cells.end());
    EXPECT_TRUE(std::adjacent_find(cells.begin(), cells.end()) == cells.end())
        << threads << " threads: a cell twice";
  }
  omp_set_num_threads(before);
  const auto& a = states[0];
  double zmin = 1e9;
  for (std::size_t m = a.bodies.marker_begin[a.spheres.size()]; m < a.markers.size(); ++m)
    zmin = std::min(zmin, a.markers.position[2][m]);
  EXPECT_LT(zmin, 0.5); // (stencils at the wall)
  auto sorted = [](std::vector<std::size_t> v) {
    std::sort(v.begin(), v.end());
    return v;
  };
  for (std::size_t t = 1; t < states.size(); ++t) {
    const auto& b = states[t];
    const std::string what = std::to_string(t + 1) + " threads";
    expect_same_state(a, b, what);
    EXPECT_TRUE(a.supports.mask == b.supports.mask) << what;
    EXPECT_EQ(a.supports.run_begin, b.supports.run_begin) << what;
    ASSERT_EQ(a.supports.runs.size(), b.supports.runs.size()) << what;
    for (std::size_t k = 0; k < a.supports.runs.size(); ++k) {
      EXPECT_EQ(a.supports.runs[k].cell, b.supports.runs[k].cell) << what << ", run " << k;
      EXPECT_EQ(a.supports.runs[k].offset, b.supports.runs[k].offset) << what << ", run " << k;
      EXPECT_EQ(a.supports.runs[k].count, b.supports.runs[k].count) << what << ", run " << k;
    }
    EXPECT_EQ(sorted(a.supports.body_cells), sorted(b.supports.body_cells)) << what;
  }
  EXPECT_GT(a.supports.body_cells.size(), 1000u);
}

TEST(SupportRuns, EmitEveryCellOfTheShapeInTheBoxOnceAndNoOtherAlsoWhenTheBoxSpansAPeriodicAxis) {
  // Balls, and balls with the sum of a sphere and a cube (the spheres' supports), in periodic boxes
  // with short axes (support boxes that span a whole axis, clamped to it), centres and radii from a
  // fixed LCG. A row whose chord holds no cell centre emitted the whole row when the box spanned
  // the x axis.
  Lcg uniform{99};
  for (int trial = 0; trial < 400; ++trial) {
    const std::array<int, 3> n{4 + int(20 * uniform()), 4 + int(60 * uniform()), 4 + int(20 * uniform())};
    const std::array<bool, 3> periodic{true, uniform() < 0.7, uniform() < 0.7};
    const double a = 1.0 + 7.0 * uniform(), reach = 2.5;
    SupportShape shape;
    for (int ax = 0; ax < 3; ++ax) {
      double& c = shape.centre[std::size_t(ax)];
      c = periodic[std::size_t(ax)] ? n[std::size_t(ax)] * uniform() : (n[std::size_t(ax)] - 1) * uniform();
    }
    const std::array<int, 6> box = support_box(n, periodic, shape.centre, a + reach);
    if (trial % 2 == 0) { // a ball
      shape.ball_radius = a + 1.5 * std::sqrt(3.0) + 1e-9;
    } else { // a sphere's support: phi ball and the cube sum of the marker sphere
      shape.ball_radius = a + 0.5 * uniform();
      shape.surface_radius = a - 0.5 * uniform();
      shape.reach = trial % 4 == 1 ? 1.5 : 2.0;
    }
    std::vector<ibm::BlockRun> runs;
    support_runs(n, periodic, box, shape, runs);
    const std::size_t cells = std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]);
    std::vector<int> hit(cells, 0);
    auto wrap = [](int i, int m) { return (i % m + m) % m; };
    // Each run's block offsets: the node of the box (lo + local index per axis) that wraps onto
    // the run's cell.
    const int nb[3] = {box[1] - box[0] + 1, box[3] - box[2] + 1, box[5] - box[4] + 1};
    for (const auto& r : runs)
      for (std::uint32_t k = 0; k < r.count; ++k) {
        ++hit[r.cell + k];
        const std::size_t local = std::size_t(r.offset) + k, cell = r.cell + k;
        ASSERT_LT(local, std::size_t(nb[0]) * std::size_t(nb[1]) * std::size_t(nb[2])) << "trial " << trial;
        const int l[3] = {int(local % std::size_t(nb[0])),
                          int(local / std::size_t(nb[0]) % std::size_t(nb[1])),
                          int(local / (std::size_t(nb[0]) * std::size_t(nb[1])))};
        const std::size_t at[3] = {cell % std::size_t(n[0]), cell / std::size_t(n[0]) % std::size_t(n[1]),
                                   cell / (std::size_t(n[0]) * std::size_t(n[1]))};
        for (int ax = 0; ax < 3; ++ax)
          ASSERT_EQ(std::size_t(wrap(box[std::size_t(2 * ax)] + l[ax], n[std::size_t(ax)])), at[ax])
              << "trial " << trial << " axis " << ax << " offset " << local;
      }
    auto image = [&](double d, int ax) {
      return periodic[std::size_t(ax)] ? d - n[std::size_t(ax)] * std::round(d / n[std::size_t(ax)]) : d;
    };
    // Inside the shape, with the radii scaled by `scale` (just below or above 1: the rounding of
    // the chords' ends), by the minimum image.
    auto inside = [&](double x, double y, double z, double scale) {
      const double d[3] = {image(x - shape.centre[0], 0), image(y - shape.centre[1], 1),
                           image(z - shape.centre[2], 2)};
      double r2 = 0.0, e2 = 0.0;
      for (double v : d) {
        r2 += v * v;
        const double e = std::max(0.0, std::abs(v) - shape.reach * scale);
        e2 += e * e;
      }
      const double R = shape.ball_radius * scale, S = shape.surface_radius * scale;
      return r2 <= R * R || (shape.surface_radius > 0.0 && e2 <= S * S);
    };
    std::vector<int> want(cells, 0); // the cells of the box (each once, wrapped) within the shape
    for (int z = box[4]; z <= box[5]; ++z)
      for (int y = box[2]; y <= box[3]; ++y)
        for (int x = box[0]; x <= box[1]; ++x)
          if (inside(x, y, z, 1.0 - 1e-12))
            want[std::size_t(wrap(x, n[0])) +
                 std::size_t(n[0]) *
                     (std::size_t(wrap(y, n[1])) + std::size_t(n[1]) * std::size_t(wrap(z, n[2])))] = 1;
    for (std::size_t c = 0; c < cells; ++c) {
      ASSERT_LE(hit[c], 1) << "trial " << trial << " cell " << c << " twice";
      const std::size_t x = c % std::size_t(n[0]), y = c / std::size_t(n[0]) % std::size_t(n[1]),
                        z = c / (std::size_t(n[0]) * std::size_t(n[1]));
      if (hit[c]) {
        ASSERT_TRUE(inside(double(x), double(y), double(z), 1.0 + 1e-12))
            << "trial " << trial << " cell " << x << " " << y << " " << z << " outside";
      }
      if (want[c]) {
        ASSERT_EQ(hit[c], 1) << "trial " << trial << " cell " << x << " " << y << " " << z << " missing";
      }
    }
  }
}

TEST(SupportRuns, HoldEveryStencilNodeOfASpheresMarkersAndEveryCellOfItsInternalVolume) {
  // Spheres at random sub-cell centres and orientations in a periodic box: every node of every
  // marker's stencil (the Roma and Peskin kernels) and every cell within a + 1/2 of the centre lie
  // in the sphere's support runs, and the runs are fewer cells than the bounding ball.
  Lcg uniform{5};
  for (const ibm::Kernel kernel : {ibm::Kernel::Roma3, ibm::Kernel::Peskin4}) {
    for (int trial = 0; trial < 12; ++trial) {
      auto cfg = periodic(48);
      cfg.kernel = kernel;
      const double a = 3.0 + 4.0 * uniform();
      SphereInit sp;
      sp.radius = a;
      sp.input_radius = a - 0.45;
      sp.position = {20.0 + uniform(), 47.5 + uniform(), 1.0 * uniform()}; // across two faces
      SystemState st = make_state(cfg, {sp});
      const double angle = 2.0 * std::numbers::pi * uniform();
      const Eigen::Vector3d axis = Eigen::Vector3d(uniform() - 0.5, uniform() - 0.5, 1.0).normalized();
      const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      for (int r = 0; r < 3; ++r)
        for (int q = 0; q < 3; ++q)
          st.bodies.rotation[st.sphere_body[0]][std::size_t(3 * r + q)] = R(r, q);
      ibm::pose_markers(st.bodies, st.markers);
      const auto n = st.fluid->size();
      const std::array<bool, 3> per{true, true, true};
      std::array<int, 6> box{};
      for (int ax = 0; ax < 3; ++ax) {
        const double c = sp.position[ax], reach = ibm::kernel_half_width(kernel) + 1.0;
        box[std::size_t(2 * ax)] = int(std::floor(c - sp.input_radius - reach));
        box[std::size_t(2 * ax + 1)] = int(std::ceil(c + sp.input_radius + reach));
      }
      std::vector<ibm::BlockRun> runs;
      support_runs(n, per, box, sphere_support(st, 0, {sp.position[0], sp.position[1], sp.position[2]}),
                   runs);
      std::vector<std::uint8_t> in(st.fluid->cells(), 0);
      std::size_t count = 0;
      for (const auto& r : runs)
        for (std::uint32_t k = 0; k < r.count; ++k, ++count)
          in[r.cell + k] = 1;
      const int w = ibm::kernel_width(kernel);
      for (std::size_t m = 0; m < st.markers.size(); ++m) {
        ibm::AxisStencil s3[3];
        for (int ax = 0; ax < 3; ++ax)
          s3[ax] = ibm::make_axis_stencil(kernel, st.markers.position[ax][m], n[ax], true);
        for (int k = 0; k < w; ++k)
          for (int j = 0; j < w; ++j)
            for (int i = 0; i < w; ++i)
              ASSERT_TRUE(in[st.fluid->index(s3[0].node[i], s3[1].node[j], s3[2].node[k])])
                  << "kernel " << int(kernel) << " trial " << trial << " marker " << m << " node " << i << j
                  << k;
      }
      for (int z = -12; z <= 12; ++z)
        for (int y = -12; y <= 12; ++y)
          for (int x = -12; x <= 12; ++x) {
            const int p[3] = {int(std::floor(sp.position[0])) + x, int(std::floor(sp.position[1])) + y,
                              int(std::floor(sp.position[2])) + z};
            const Eigen::Vector3d d(p[0] - sp.position[0], p[1] - sp.position[1], p[2] - sp.position[2]);
            if (d.norm() < a + 0.5) {
              ASSERT_TRUE(
                  in[st.fluid->index((p[0] + n[0]) % n[0], (p[1] + n[1]) % n[1], (p[2] + n[2]) % n[2])])
                  << "trial " << trial << " internal cell " << p[0] << " " << p[1] << " " << p[2];
            }
          }
      const double bound = sphere_support_bound(st, 0);
      EXPECT_LT(double(count), 4.0 / 3.0 * std::numbers::pi * bound * bound * bound);
    }
  }
}

TEST(MakeState, RefusesWhatDoesNotFitTheMemoryNamingTheEstimate) {
  auto c = periodic(16);
  c.lattice.size = {4096, 4096, 4096};
  try {
    (void)make_state(c, {});
    FAIL() << "a 4096^3 box was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("needs about"), std::string::npos) << m;
    EXPECT_NE(m.find("GiB"), std::string::npos) << m;
  }
  EXPECT_GT(estimate_memory_bytes(c, 0, 0), 4096.0 * 4096 * 4096 * 200);
}

} // namespace
} // namespace lbmix::coupling
