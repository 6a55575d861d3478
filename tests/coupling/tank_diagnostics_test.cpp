// The tank diagnostics (scenarios/tank_diagnostics.hpp) against closed forms, on small states built
// by hand (a 48 x 48 x 40 tank with the paper's impeller scaled to it, the fluid never stepped): the
// sphere-slab volume, the cap fraction of an overlap, the phase locking of Fig. 12, the slip Reynolds
// number of Fig. 4 in a uniform flow, <z_p> and rms of a known arrangement, the plane solids fraction
// of a disc, a sphere still on the floor (Fig. 11), the power number of a known torque, the
// impeller's volume per layer, and the restart equivalence of the observer.
#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"
#include "coupling/io/h5.hpp"
#include "coupling/scenarios/tank_diagnostics.hpp"
#include "coupling/step/system_state.hpp"

#include "ibm/pitched_blade_turbine.hpp"
#include "test_dir.hpp"

#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <functional>
#include <gtest/gtest.h>
#include <map>
#include <numbers>
#include <omp.h>
#include <variant>

namespace lbmix::coupling {
namespace {

constexpr double pi = std::numbers::pi;

// A tank of L = 48 (H = 40): the impeller's shaft reaches exactly to the lid (H/2 above the centre).
TankGeometry small_tank(int kinds = 1) {
  TankGeometry g;
  g.width = 48;
  g.height = 40;
  g.impeller = ibm::derksen2012_turbine(48);
  g.impeller_diameter = g.impeller.diameter;
  g.a0 = 4;
  g.nu = 0.05;
  g.tau = 3 * g.nu + 0.5;
  g.steps_per_revolution = 40;
  g.revolutions_per_step = 1.0 / 40;
  g.angular_velocity = 2 * pi / 40;
  g.tip_speed = pi * g.impeller_diameter / 40;
  g.impeller_centre = {23.5, 23.5, 19.5};
  g.spheres_per_kind.assign(std::size_t(kinds), 1);
  return g;
}

SystemState small_state(const TankGeometry& g, const std::vector<SphereInit>& spheres) {
  SuspensionConfig c;
  c.lattice.size = {g.width, g.width, g.height};
  c.lattice.boundaries = lbm::Boundaries::all_walls();
  c.lattice.collision.tau = g.tau;
  BodyInit imp;
  imp.name = "impeller";
  imp.markers = ibm::pitched_blade_turbine_markers(g.impeller).markers;
  imp.kinematics = BodyKinematics::Rotating;
  imp.centre = {g.impeller_centre[0], g.impeller_centre[1], g.impeller_centre[2]};
  imp.angular_velocity = {0, 0, -g.angular_velocity};
  auto s = make_state(c, spheres, {imp});
  for (int k = 0; k < 3; ++k) { // the loads as a step leaves them (the body-loads stage sizes them)
    s.loads.force[std::size_t(k)].assign(s.body_count(), 0.0);
    s.loads.torque[std::size_t(k)].assign(s.body_count(), 0.0);
  }
  return s;
}

SphereInit sphere(double x, double y, double z, double a, double density = 2.5, int type = 0) {
  SphereInit s;
  s.position = {x, y, z};
  s.radius = a;
  s.density = density;
  s.type = type;
  return s;
}

// Drives an observer like the run driver: on_step for the steps [from, to] (the initial state
// first when from == 0), with `prepare(state, step, report)` setting the state of each step.
using Prepare = std::function<void(SystemState&, long long, StepReport&)>;
void drive(TankDiagnostics& d, SystemState& s, long long from, long long to, const Prepare& prepare) {
  for (long long n = from; n <= to; ++n) {
    StepReport r;
    s.step = n;
    update_body_poses(s, n);
    if (prepare)
      prepare(s, n, r);
    StepPhase p;
    p.step = n;
    p.initial = n == 0;
    p.last = n == to;
    p.final_step = to;
    d.on_step(s, r, p);
  }
  StepPhase p;
  p.step = to;
  p.last = true;
  d.on_finish(s, p);
}

// A figure of add_figures, as a double.
double figure(const TankDiagnostics& d, const std::string& key) {
  FlatJson j;
  d.add_figures(j);
  for (const auto& [k, v] : j.entries())
    if (k == key) {
      if (const auto* x = std::get_if<double>(&v))
        return *x;
      if (const auto* n = std::get_if<long long>(&v))
        return double(*n);
    }
  ADD_FAILURE() << key << " not in " << j.dump();
  return std::nan("");
}

std::vector<double> read(const std::filesystem::path& run, const std::string& path) {
  return H5File::open_read(run / "run.h5").read<double>(path);
}

double column(const std::filesystem::path& run, std::size_t row, const std::string& name) {
  const auto f = H5File::open_read(run / "run.h5");
  const auto cols = f.read_string_attribute("/series/tank", "columns");
  std::size_t k = 0, at = std::string::npos;
  std::size_t start = 0;
  while (start <= cols.size()) {
    const auto end = std::min(cols.find(',', start), cols.size());
    if (cols.substr(start, end - start) == name)
      at = k;
    ++k;
    start = end + 1;
  }
  EXPECT_NE(at, std::string::npos) << name << " not in " << cols;
  const auto d = f.dims("/series/tank");
  return f.read<double>("/series/tank")[row * d[1] + at];
}

TEST(TankDiagnostics, SphereSlabVolumesSumToTheSphere) {
  const double a = 2.7, zc = 3.3, v = 4.0 / 3.0 * pi * a * a * a;
  double sum = 0;
  for (int k = -2; k < 10; ++k)
    sum += sphere_slab_volume(zc, a, k, k + 1);
  EXPECT_NEAR(sum, v, 1e-12 * v);
  EXPECT_NEAR(sphere_slab_volume(zc, a, zc - a - 1, zc), v / 2, 1e-12 * v); // half of it
  EXPECT_EQ(sphere_slab_volume(zc, a, zc + a, zc + a + 1), 0.0);
  // A thin slab through the centre, |z - zc| <= h: pi (2 a^2 h - 2 h^3/3).
  const double h = 1e-3;
  EXPECT_NEAR(sphere_slab_volume(zc, a, zc - h, zc + h), pi * (2 * a * a * h - 2 * h * h * h / 3),
              1e-12 * a * a * h);
}

TEST(TankDiagnostics, OverlapIsTheCapVolumeFraction) {
  EXPECT_EQ(cap_volume_fraction(0.0), 0.0);
  EXPECT_EQ(cap_volume_fraction(-0.1), 0.0);
  EXPECT_DOUBLE_EQ(cap_volume_fraction(1.0), 0.5);
  EXPECT_DOUBLE_EQ(cap_volume_fraction(2.0), 1.0);
  // h = 0.1 a: pi h^2 (3a - h)/3 over (4/3) pi a^3 = 0.01 * 2.9/4, not the radius fraction 0.1.
  EXPECT_DOUBLE_EQ(cap_volume_fraction(0.1), 0.01 * 2.9 / 4);
}

TEST(TankDiagnostics, PhaseLockingPicksOneStepPerBladePassage) {
  std::vector<long long> picked;
  for (long long n = 0; n < 3600; ++n)
    if (at_impeller_position(n, 3600, 45, 4))
      picked.push_back(n);
  EXPECT_EQ(picked, (std::vector<long long>{450, 1350, 2250, 3150})); // 45 degrees at 0.1 degree a step
  picked.clear();
  for (long long n = 0; n < 36; ++n)
    if (at_impeller_position(n, 36, 45, 4))
      picked.push_back(n);
  EXPECT_EQ(picked, (std::vector<long long>{4, 13, 22, 31})); // targets 4.5 + 9k: the half step below
  picked.clear();
  for (long long n = 0; n < 3600; ++n)
    if (at_impeller_position(n, 3600, 45, 4, 10.0)) // blade 0 at 10 degrees at t = 0
      picked.push_back(n);
  EXPECT_EQ(picked, (std::vector<long long>{550, 1450, 2350, 3250}));
}

// Fig. 4: in a uniform flow U, spheres at rest have Re_slip = |U| 2a/nu for both cubes, although
// the fluid inside another sphere (in A's 4a cube) and inside the impeller (in C's 4a cube) moves
// otherwise: those nodes are not liquid.
TEST(TankDiagnostics, SlipReynoldsNumberOfASphereAtRestInAUniformFlow) {
  test::TempDir dir;
  const auto g = small_tank();
  auto s = small_state(
      g, {sphere(8.2, 8.1, 8.3, 3.0), sphere(14.5, 8.1, 8.3, 3.0), sphere(23.5, 23.5, 13.3, 3.0)});
  TankDiagnosticsConfig cfg;
  cfg.slip_times = {0.5}; // step 20
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, cfg, 3);
  const Eigen::Vector3d U(0.01, 0.0, 0.004);
  const ibm::PitchedBladeTurbineShape shape(g.impeller);
  drive(d, s, 0, 20, [&](SystemState& st, long long n, StepReport&) {
    if (n != 20)
      return;
    const ibm::Vec3 c{g.impeller_centre[0], g.impeller_centre[1], g.impeller_centre[2]};
    const auto R = st.bodies.rotation[3];
    st.fluid->initialise([&](int x, int y, int z) {
      const Eigen::Vector3d p(x, y, z);
      if ((p - st.spheres.position[1]).norm() < 3.0)
        return lbm::Macroscopic<double>{1.0, {-0.05, 0.02, 0.0}};
      if (shape.closest_lab({double(x), double(y), double(z)}, c, R).distance < 0)
        return lbm::Macroscopic<double>{1.0, {0.0, 0.1, -0.1}};
      return lbm::Macroscopic<double>{1.0, {U[0], U[1], U[2]}};
    });
  });
  const double re = U.norm() * 2 * 3.0 / g.nu;
  for (const char* cube : {"/tank/slip/tN_0p5/reynolds_cube_3a", "/tank/slip/tN_0p5/reynolds_cube_4a"}) {
    const auto v = read(dir.path(), cube);
    ASSERT_EQ(v.size(), 3u);
    EXPECT_NEAR(v[0], re, 1e-9 * re) << cube;
    EXPECT_NEAR(v[2], re, 1e-9 * re) << cube;
  }
  // The impeller's hub is in C's 4a cube: had its nodes counted, C's Re would differ.
  EXPECT_NEAR(figure(d, "slip_re_median_tN_0p5_cube_4a"), re, 1e-9 * re);
  EXPECT_EQ(figure(d, "slip_re_above_50_fraction_tN_0p5_cube_3a"), re > 50 ? 1.0 : 0.0);
}

// Figs. 3, 14: a known arrangement of two kinds; and Fig. 5's initial profile holds every sphere's
// volume (the sphere-slab volumes sum to the sphere over the layers).
TEST(TankDiagnostics, MeanAndRmsHeightOfAKnownArrangement) {
  test::TempDir dir;
  const auto g = small_tank(2);
  std::vector<SphereInit> in;
  const double zp0[] = {5, 10, 15, 20}, zp1[] = {8, 12};
  for (int i = 0; i < 4; ++i)
    in.push_back(sphere(6 + 9 * i, 8, zp0[i] - 0.5, 3.0, 2.0, 0));
  for (int i = 0; i < 2; ++i)
    in.push_back(sphere(6 + 9 * i, 40, zp1[i] - 0.5, 3.0, 3.0, 1));
  auto s = small_state(g, in);
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, TankDiagnosticsConfig{}, 6);
  drive(d, s, 0, 0, nullptr);
  // Equal volumes: the mass weights are the densities 2 and 3.
  const double mean = (2.0 * (5 + 10 + 15 + 20) + 3.0 * (8 + 12)) / (4 * 2.0 + 2 * 3.0);
  double var = 0;
  for (double z : zp0)
    var += 2.0 * (z - mean) * (z - mean);
  for (double z : zp1)
    var += 3.0 * (z - mean) * (z - mean);
  var /= 14.0;
  const double H = 40;
  EXPECT_NEAR(column(dir.path(), 0, "z_mean_over_H"), mean / H, 1e-14);
  EXPECT_NEAR(column(dir.path(), 0, "z_rms_over_H"), std::sqrt(var) / H, 1e-14);
  EXPECT_NEAR(column(dir.path(), 0, "z_mean_over_H_kind0"), 12.5 / H, 1e-14);
  EXPECT_NEAR(column(dir.path(), 0, "z_rms_over_H_kind0"), std::sqrt(31.25) / H, 1e-14);
  EXPECT_NEAR(column(dir.path(), 0, "z_mean_over_H_kind1"), 10.0 / H, 1e-14);
  EXPECT_NEAR(column(dir.path(), 0, "z_rms_over_H_kind1"), 2.0 / H, 1e-14);
  EXPECT_NEAR(figure(d, "z_mean_over_H_initial"), mean / H, 1e-14);
  EXPECT_NEAR(figure(d, "z_mean_over_H_max"), mean / H, 1e-14);
  EXPECT_EQ(figure(d, "tN_at_z_mean_max"), 0.0);
  EXPECT_EQ(figure(d, "spheres"), 6.0);
  // The initial profile: per kind, sum of phi times the layer's open volume = the kind's volume.
  const auto phi = read(dir.path(), "/tank/profiles/initial/solids_fraction");
  const auto open = read(dir.path(), "/tank/layer_open_fraction");
  ASSERT_EQ(phi.size(), 3u * 40u);
  const double v = 4.0 / 3.0 * pi * 27.0;
  const double expect[] = {4 * v, 2 * v, 6 * v};
  for (int r = 0; r < 3; ++r) {
    double sum = 0;
    for (int k = 0; k < 40; ++k)
      sum += phi[std::size_t(r * 40 + k)] * open[std::size_t(k)] * 48.0 * 48.0;
    EXPECT_NEAR(sum, expect[r], 1e-10 * expect[r]) << "row " << r;
  }
}

// The impeller's volume per node layer (the profiles' solids fraction excludes it) adds up to the
// closed-form volume of blades, hub and shaft.
TEST(TankDiagnostics, ImpellerVolumeOverTheLayersIsItsVolume) {
  test::TempDir dir;
  const auto g = small_tank();
  auto s = small_state(g, {sphere(8, 8, 8, 3.0)});
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, TankDiagnosticsConfig{}, 1);
  drive(d, s, 0, 0, nullptr);
  const auto open = read(dir.path(), "/tank/layer_open_fraction");
  double vi = 0;
  for (double f : open)
    vi += (1 - f) * 48.0 * 48.0;
  const double exact = ibm::pitched_blade_turbine_volume(g.impeller);
  EXPECT_NEAR(vi / exact, 1.0, 1e-4) << vi << " vs " << exact;
  EXPECT_DOUBLE_EQ(open[0], 1.0); // below the impeller
}

// Fig. 11: a sphere resting on the floor is near the bottom and still; its still periods are
// counted with their durations, clipped to the average window (and censored where clipped).
TEST(TankDiagnostics, ASphereRestingOnTheFloorIsNearTheBottomAndStill) {
  test::TempDir dir;
  const auto g = small_tank();
  auto s = small_state(g, {sphere(8, 8, 3.0 - 0.5, 3.0), sphere(30, 8, 30, 3.0)});
  TankDiagnosticsConfig cfg;
  cfg.interval_revolutions = 0.25;
  cfg.average_window = {0.5, 2.0}; // steps 21 .. 80
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, cfg, 2);
  // Still at steps 0-50, moving 51-55, still 56-65, moving 66, still 67-80.
  drive(d, s, 0, 80, [](SystemState& st, long long n, StepReport&) {
    const bool moving = (n >= 51 && n <= 55) || n == 66;
    st.spheres.velocity[0] = moving ? Eigen::Vector3d(0.1, 0, 0) : Eigen::Vector3d::Zero();
    st.spheres.velocity[1] = Eigen::Vector3d(0, 0, 0); // at rest, but far from the floor
  });
  const auto edges = read(dir.path(), "/tank/near_bottom/still_time_edges_revolutions");
  const auto counts = read(dir.path(), "/tank/near_bottom/still_time_counts");
  const auto censored = read(dir.path(), "/tank/near_bottom/still_time_counts_censored");
  auto bin = [&](double tau) {
    for (std::size_t b = 0; b + 1 < edges.size(); ++b)
      if (tau >= edges[b] && tau < edges[b + 1])
        return b;
    return edges.size();
  };
  std::vector<double> ec(counts.size(), 0), ecens(counts.size(), 0);
  ec[bin(30 / 40.0)] += 1; // [21, 50], clipped at the window's start
  ecens[bin(30 / 40.0)] += 1;
  ec[bin(10 / 40.0)] += 1; // [56, 65]
  ec[bin(14 / 40.0)] += 1; // [67, 80], open at the window's end
  ecens[bin(14 / 40.0)] += 1;
  EXPECT_EQ(counts, ec);
  EXPECT_EQ(censored, ecens);
  const auto f = H5File::open_read(dir.path() / "run.h5");
  EXPECT_DOUBLE_EQ(f.read_double_attribute("/tank/near_bottom", "near_bottom_fraction"), 0.5);
  // Speeds: 54 sphere-steps at rest (the first bin, below 1e-5 v_tip) and 6 at 0.1/v_tip.
  const auto sc = read(dir.path(), "/tank/near_bottom/speed_counts");
  EXPECT_EQ(sc[0], 54.0);
  double sum = 0;
  for (double c : sc)
    sum += c;
  EXPECT_EQ(sum, 60.0);
  EXPECT_EQ(figure(d, "still_periods"), 3.0);
  EXPECT_DOUBLE_EQ(figure(d, "near_bottom_fraction_mean"), 0.5);
  EXPECT_EQ(column(dir.path(), 0, "near_bottom_fraction"), 0.5);
}

// Figs. 6, 7: a sphere cut through its centre by the mid-plane covers pi a^2 of it (to the
// rasterisation's accuracy, averaged over offsets); one resting on the floor covers pi a0^2 of the
// plane z = a0; the hub's nodes are never liquid.
TEST(TankDiagnostics, PlaneSolidsFractionOfASphereCutThroughItsCentreIsItsDisc) {
  test::TempDir dir;
  const auto g = small_tank();
  const double a = 4.3;
  auto s = small_state(g, {sphere(6.37, 24.0, 10.61, a), sphere(30.2, 9.1, 3.5, 4.0)});
  TankDiagnosticsConfig cfg;
  cfg.interval_revolutions = 0.1;  // every 4 steps
  cfg.average_window = {0.5, 2.0}; // 15 samples
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, cfg, 2);
  drive(d, s, 0, 80, [](SystemState& st, long long n, StepReport&) {
    st.spheres.position[0] = Eigen::Vector3d(6.37 + 0.0371 * double(n), 24.0, 10.61 + 0.0513 * double(n));
    st.spheres.position[1] = Eigen::Vector3d(30.2 + 0.0771 * double(n), 9.1 + 0.0573 * double(n), 3.5);
    st.spheres.velocity[0] = Eigen::Vector3d(0.01, 0, 0);
  });
  EXPECT_EQ(d.average_window_samples(), 15);
  auto total = [&](const char* p) {
    double sum = 0;
    for (double v : read(dir.path(), p))
      sum += v;
    return sum;
  };
  EXPECT_NEAR(total("/tank/planes/mid_solids_fraction") / (pi * a * a), 1.0, 0.03);
  EXPECT_NEAR(total("/tank/planes/bottom_solids_fraction") / (pi * 16.0), 1.0, 0.05);
  // Node (x = 23, y = 24, z = 19) is in the hub (radius 1.92 about x = y = 23.5): never liquid.
  const auto liquid = read(dir.path(), "/tank/planes/mid_liquid_fraction");
  const auto speed = read(dir.path(), "/tank/planes/mid_liquid_speed_over_tip");
  const auto solid_speed = read(dir.path(), "/tank/planes/mid_solids_speed_over_tip");
  EXPECT_EQ(liquid[23 + 48 * 19], 0.0);
  EXPECT_TRUE(std::isnan(speed[23 + 48 * 19]));
  EXPECT_EQ(liquid[2 + 48 * 35], 1.0);
  EXPECT_NEAR(speed[2 + 48 * 35], 0.0, 1e-15); // the fluid at rest
  EXPECT_NEAR(solid_speed[8 + 48 * 12], 0.01 / g.tip_speed, 1e-15);
}

// The power number N_p = 2 pi N T/(rho N^3 D^5) of a known torque on the impeller, in the series and
// in the summary (over the average window).
TEST(TankDiagnostics, PowerNumberOfAKnownTorque) {
  test::TempDir dir;
  const auto g = small_tank();
  auto s = small_state(g, {sphere(8, 8, 8, 3.0)});
  TankDiagnosticsConfig cfg;
  cfg.interval_revolutions = 0.1;
  cfg.average_window = {0.5, 1.0};
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, cfg, 1);
  const double T = 0.002;
  drive(d, s, 0, 40, [&](SystemState& st, long long n, StepReport& r) {
    // The fluid resists the rotation about -z: its torque on the impeller points up. Outside the
    // average window the torque is doubled, so the summary shows which steps it averaged.
    st.loads.torque[2][1] = n > 20 ? T : 2 * T;
    r.contact.new_contacts = n == 7 ? 2 : 0;
    r.contact.max_overlap_over_radius = n == 7 ? 0.1 : 0.0;
  });
  const double N = 1.0 / 40, D = g.impeller_diameter;
  const double np = 2 * pi * N * T / (N * N * N * std::pow(D, 5));
  EXPECT_TRUE(std::isnan(column(dir.path(), 0, "power_number"))); // no step before the initial state
  EXPECT_NEAR(column(dir.path(), 1, "power_number"), 2 * np, 1e-12 * np);
  EXPECT_NEAR(column(dir.path(), 10, "power_number"), np, 1e-12 * np);
  EXPECT_EQ(column(dir.path(), 2, "impeller_new_contacts"), 2.0); // steps 5-8
  EXPECT_DOUBLE_EQ(column(dir.path(), 2, "impeller_overlap_max_volume_fraction"), 0.01 * 2.9 / 4);
  EXPECT_EQ(figure(d, "impeller_contacts"), 2.0);
  EXPECT_NEAR(figure(d, "power_number_mean"), np, 1e-12 * np); // steps 21-40
  EXPECT_EQ(figure(d, "power_number_from_tN"), 0.5);
  EXPECT_EQ(figure(d, "power_number_to_tN"), 1.0);
  EXPECT_DOUBLE_EQ(figure(d, "impeller_overlap_max"), 0.01 * 2.9 / 4);
}

// --- restart equivalence --------------------------------------------------------------------

void collect(const H5File& f, const std::string& group, std::map<std::string, std::vector<double>>& out) {
  for (const auto& name : f.children(group)) {
    const std::string p = (group == "/" ? "" : group) + "/" + name;
    if (f.is_group(p))
      collect(f, p, out);
    else
      out[p] = f.read<double>(p);
  }
}

// A state that is a function of the step: spheres of two kinds moving on smooth paths (one of them
// lying on the floor at times), a sheared fluid, the impeller's torque and contacts.
void motion(SystemState& s, long long n, StepReport& r) {
  const double t = double(n);
  for (std::size_t i = 0; i < s.spheres.size(); ++i) {
    const double k = double(i) + 1;
    Eigen::Vector3d x(6 + 5 * k + 2 * std::sin(0.05 * t * k), 40 - 5 * k + 2 * std::cos(0.07 * t),
                      4 + 3 * k + 3 * std::sin(0.031 * t * k));
    Eigen::Vector3d v(0.1 * std::cos(0.05 * t * k), -0.14 * std::sin(0.07 * t),
                      0.09 * std::cos(0.031 * t * k));
    if (i == 0) {
      x[2] = 2.0; // resting on the floor: z_p = a
      v = (n / 7) % 3 == 1 ? Eigen::Vector3d(0.2, 0, 0) : Eigen::Vector3d::Zero(); // still 35-48 etc.
    }
    s.spheres.position[i] = x;
    s.spheres.velocity[i] = v;
    s.spheres.angular_velocity[i] = Eigen::Vector3d(0.01 * k, std::sin(t), 0.0);
  }
  s.loads.torque[2][s.spheres.size()] = 1e-3 * (1 + 0.1 * std::sin(0.3 * t));
  r.contact.new_contacts = n % 9 == 0 ? 1 : 0;
  r.contact.in_contact = n % 3;
  r.contact.max_overlap_over_radius = 0.01 * double(n % 5);
}

// Five spheres of two kinds (one on the floor at times) in a sheared fluid, with windows, slip
// times and the average window inside 80 steps (2 revolutions). One state serves every run: motion()
// sets everything the observer reads at every step, and the fluid is never stepped.
struct MovingCase {
  TankGeometry g = small_tank(2);
  TankDiagnosticsConfig cfg;
  SystemState s;
  MovingCase() {
    std::vector<SphereInit> in;
    for (int i = 0; i < 5; ++i)
      in.push_back(
          sphere(6 + 5 * (i + 1), 40 - 5 * (i + 1), 4 + 3 * (i + 1), 2.5, 2.0 + 0.5 * (i % 2), i % 2));
    in[0].position[2] = 2.0;
    cfg.interval_revolutions = 0.2; // every 8 steps
    cfg.profile_windows = {{0, 0.5}, {0.5, 1}, {1, 2}};
    cfg.average_window = {0.5, 2.0};
    cfg.slip_times = {0.25, 1.5};
    s = small_state(g, in);
    s.fluid->initialise([](int x, int y, int z) {
      return lbm::Macroscopic<double>{1.0, {0.001 * z, 0.0005 * x, -0.0002 * y}};
    });
  }
  // Steps [from, to] into the output folder `run` (a new one, or resumed at the checkpoint).
  FlatJson run(const std::filesystem::path& run, long long from, long long to,
               const std::filesystem::path& checkpoint = {}) {
    auto out = from == 0 ? RunOutput::create(OutputFolder::create(run, false), std::nullopt, {})
                         : RunOutput::resume(OutputFolder::open_existing(run), std::nullopt, from - 1);
    TankDiagnostics d(*out, g, cfg, 5);
    if (from > 0)
      d.load(CheckpointReader(checkpoint), "observer/tank/");
    drive(d, s, from, to, motion);
    if (from == 0 && !checkpoint.empty()) {
      CheckpointWriter w(checkpoint);
      d.save(w, "observer/tank/");
      w.commit();
    }
    if (to == 80) {
      EXPECT_EQ(d.angle_resolved_samples(), 6); // steps 25, 35, ..., 75 (45 degrees + k 90)
    }
    FlatJson j;
    d.add_figures(j);
    return j;
  }
};

std::map<std::string, std::vector<double>> datasets(const std::filesystem::path& run) {
  std::map<std::string, std::vector<double>> out;
  collect(H5File::open_read(run / "run.h5"), "/", out);
  return out;
}

void expect_same_bits(const std::filesystem::path& a_run, const std::filesystem::path& b_run) {
  const auto a = datasets(a_run), b = datasets(b_run);
  ASSERT_GE(a.size(), 20u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [path, va] : a) {
    ASSERT_TRUE(b.count(path)) << path;
    const auto& vb = b.at(path);
    ASSERT_EQ(va.size(), vb.size()) << path;
    for (std::size_t i = 0; i < va.size(); ++i)
      ASSERT_EQ(std::memcmp(&va[i], &vb[i], sizeof(double)), 0)
          << path << "[" << i << "]: " << va[i] << " vs " << vb[i];
  }
}

TEST(TankDiagnostics, ResumedObserverWritesTheSameBits) {
  test::TempDir dir;
  MovingCase c;
  const long long split = 42; // between two samples (40 and 48), in a still period (35-48)
  const auto straight = c.run(dir.path() / "straight", 0, 80);
  c.run(dir.path() / "split", 0, split, dir.path() / "checkpoint.h5");
  const auto resumed = c.run(dir.path() / "split", split + 1, 80, dir.path() / "checkpoint.h5");
  EXPECT_EQ(straight.dump(), resumed.dump());
  expect_same_bits(dir.path() / "straight", dir.path() / "split");
  // The test covers what it claims: both slip times, every window, the planes and the still times.
  const auto a = datasets(dir.path() / "straight");
  for (const char* p :
       {"/tank/slip/tN_0p25/reynolds_cube_3a", "/tank/slip/tN_1p5/reynolds_cube_4a",
        "/tank/profiles/tN_0_0p5/solids_fraction", "/tank/profiles/tN_1_2/spin_over_omega",
        "/tank/profiles/tN_0p5_2/speed_over_tip", "/tank/planes/mid_liquid_speed_over_tip",
        "/tank/angle_resolved/solids_fraction", "/tank/near_bottom/still_time_counts", "/series/tank"})
    EXPECT_TRUE(a.count(p)) << p;
  double periods = 0;
  for (double v : a.at("/tank/near_bottom/still_time_counts"))
    periods += v;
  EXPECT_GE(periods, 2.0);
}

// The parallel loops (impeller nodes of a plane, the slip cubes, the impeller's cells) write one
// node or sphere each: 1 and 2 threads give the same bits.
TEST(TankDiagnostics, OneAndTwoThreadsWriteTheSameBits) {
  test::TempDir dir;
  MovingCase c;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = c.run(dir.path() / "t1", 0, 32); // a slip time, 2 plane samples, an angle sample
  omp_set_num_threads(2);
  const auto two = c.run(dir.path() / "t2", 0, 32);
  omp_set_num_threads(before);
  EXPECT_EQ(one.dump(), two.dump());
  expect_same_bits(dir.path() / "t1", dir.path() / "t2");
}

TEST(TankDiagnostics, RefusesASphereTypeBeyondTheKinds) {
  test::TempDir dir;
  const auto g = small_tank(1);
  auto s = small_state(g, {sphere(8, 8, 8, 3.0, 2.5, 1)});
  auto out = RunOutput::create(OutputFolder::create(dir.path(), false), std::nullopt, {});
  TankDiagnostics d(*out, g, TankDiagnosticsConfig{}, 1);
  StepReport r;
  StepPhase p;
  p.initial = true;
  EXPECT_THROW(d.on_step(s, r, p), InputError);
}

} // namespace
} // namespace lbmix::coupling
