// The `lbmix run` case file (coupling/case_config.hpp) and the run scenario (scenarios/box.hpp):
// a full case parses to the right SuspensionConfig, reference.toml is exactly the defaults, every
// kind of bad input is an InputError naming the key, overlaps name the spheres, and a tiny run
// writes run.h5 / run.xdmf / summary.json / config.toml without ever overwriting an earlier one.
#include "coupling/errors.hpp"
#include "coupling/io/config.hpp"
#include "coupling/io/h5.hpp"
#include "coupling/scenarios/box.hpp"
#include "coupling/scenarios/case_config.hpp"
#include "test_dir.hpp"

#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

namespace lbmix::coupling {
namespace {

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The message of the InputError that reading `text` throws, or "" if it reads cleanly.
std::string problem_of(const std::string& text) {
  try {
    (void)read_case_string(text, "case.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

constexpr const char* full_case = R"(
[domain]
size = [40, 30, 50]

[boundaries]
x_minus = "periodic"
x_plus = "periodic"
y_minus = "periodic"
y_plus = "periodic"
z_minus = "wall"
z_plus = "wall"
z_plus_velocity = [0.02, -0.01, 0.0]

[fluid]
nu = 0.01
collision = "mrt"
magic = 0.25
body_force = [1e-5, 0, -2e-6]

[fluid.mrt]
s_e = 1.1
s_q = 1.2

[ibm]
kernel = "peskin4"
marker_spacing = 0.6
iterations = 5
tolerance = 1e-4

[particles]
gravity = [0, 0, -1e-4]
restitution = 0.9
friction = 0.2
lubrication = false
s0_over_a = 0.3
s1_over_a = 1e-3
reference_radius = 5.0
lubrication_model = "exact"
integrator = "split_derivative"

[[spheres]]
position = [10, 10, 20]
radius = 5
input_radius = 4.6
density = 2.0
velocity = [0.001, 0, 0]
angular_velocity = [0, 0, 0.002]
type = 3

[[spheres]]
position = [30, 15, 30]
radius = 4
motion = "fixed"

[[spheres]]
position = [20, 20, 40]
radius = 3
motion = "driven"
velocity = [0.01, 0, 0]
angular_velocity = [0, 0.01, 0]

[run]
steps = 500
output_interval = 50
slice_interval = 100
field_interval = 250
slice_axis = "x"
slice_index = 7
sphere_series_max = 2
progress_interval_s = 1.5
max_fluid_speed = 0.4

[units]
dx_m = 1e-4
dt_s = 1e-3
rho_kg_m3 = 1000
)";

TEST(CaseConfig, FullCaseParsesToTheRightSuspensionConfig) {
  const auto c = read_case_string(full_case, "full.toml");
  const auto& lc = c.suspension.lattice;
  EXPECT_EQ(lc.size, (std::array<int, 3>{40, 30, 50}));
  for (int f = 0; f < 4; ++f)
    EXPECT_EQ(lc.boundaries.faces[f].type, lbm::FaceType::Periodic) << f;
  EXPECT_EQ(lc.boundaries.faces[lbm::ZMinus].type, lbm::FaceType::Wall);
  EXPECT_EQ(lc.boundaries.faces[lbm::ZPlus].type, lbm::FaceType::Wall);
  EXPECT_EQ(lc.boundaries.faces[lbm::ZPlus].velocity, (std::array<double, 3>{0.02, -0.01, 0.0}));
  EXPECT_EQ(lc.boundaries.faces[lbm::ZMinus].velocity, (std::array<double, 3>{0, 0, 0}));
  EXPECT_DOUBLE_EQ(lc.collision.tau, 3 * 0.01 + 0.5);
  EXPECT_EQ(lc.collision.kind, lbm::CollisionKind::MRT);
  EXPECT_EQ(lc.collision.magic, 0.25);
  EXPECT_EQ(lc.collision.mrt.s_e, 1.1);
  EXPECT_EQ(lc.collision.mrt.s_q, 1.2);
  EXPECT_EQ(lc.collision.mrt.s_eps, lbm::MrtRates{}.s_eps); // not given: default
  EXPECT_EQ(c.suspension.body_force, (std::array<double, 3>{1e-5, 0, -2e-6}));
  EXPECT_EQ(c.suspension.kernel, ibm::Kernel::Peskin4);
  EXPECT_EQ(c.suspension.marker_spacing, 0.6);
  EXPECT_EQ(c.suspension.forcing_iterations, 5);
  EXPECT_EQ(c.suspension.forcing_tolerance, 1e-4);
  EXPECT_EQ(c.suspension.gravity, Eigen::Vector3d(0, 0, -1e-4));
  EXPECT_EQ(c.suspension.collision.restitution, 0.9);
  EXPECT_EQ(c.suspension.collision.friction, 0.2);
  EXPECT_FALSE(c.suspension.lubrication);
  EXPECT_EQ(c.suspension.lubrication_s0_over_a, 0.3);
  EXPECT_EQ(c.suspension.lubrication_s1_over_a, 1e-3);
  EXPECT_EQ(c.suspension.lubrication_reference_radius, 5.0);
  EXPECT_EQ(c.suspension.lubrication_model, lbmix::particles::LubricationModel::Exact);
  EXPECT_EQ(c.suspension.integrator, ParticleIntegrator::SplitDerivative);

  ASSERT_EQ(c.spheres.size(), 3u);
  const auto& s0 = c.spheres[0];
  EXPECT_EQ(s0.position, Eigen::Vector3d(10, 10, 20));
  EXPECT_EQ(s0.radius, 5.0);
  EXPECT_EQ(s0.input_radius, 4.6);
  EXPECT_EQ(s0.density, 2.0);
  EXPECT_EQ(s0.velocity, Eigen::Vector3d(0.001, 0, 0));
  EXPECT_EQ(s0.angular_velocity, Eigen::Vector3d(0, 0, 0.002));
  EXPECT_EQ(s0.type, 3);
  EXPECT_EQ(s0.motion, SphereMotion::Free);
  EXPECT_EQ(c.spheres[1].motion, SphereMotion::Fixed);
  EXPECT_EQ(c.spheres[1].density, SphereInit{}.density);
  EXPECT_EQ(c.spheres[2].motion, SphereMotion::Driven);
  EXPECT_EQ(c.spheres[2].angular_velocity, Eigen::Vector3d(0, 0.01, 0));

  EXPECT_EQ(c.run.steps, 500);
  EXPECT_EQ(c.run.output_interval, 50);
  EXPECT_EQ(c.run.slice_interval, 100);
  EXPECT_EQ(c.run.field_interval, 250);
  EXPECT_EQ(c.run.slice_axis, 0);
  EXPECT_EQ(c.run.slice_index, 7);
  EXPECT_EQ(c.run.sphere_series_max, 2);
  EXPECT_EQ(c.run.progress_interval_s, 1.5);
  EXPECT_EQ(c.run.max_fluid_speed, 0.4);
  ASSERT_TRUE(c.units.has_value());
  EXPECT_EQ(c.units->dx(), 1e-4);
  EXPECT_EQ(c.units->dt(), 1e-3);
  // nu_SI = nu_lat dx^2/dt = 0.01 * 1e-8 / 1e-3; relative 1e-12: a few roundings of the product.
  EXPECT_NEAR(c.units->nu_si(), 1e-7, 1e-19);
}

TEST(CaseConfig, ResolvedConfigReadsBackToTheSameCase) {
  const auto a = read_case_string(full_case, "full.toml");
  const auto b = read_case_string(a.resolved_toml, "config.toml");
  EXPECT_EQ(b.resolved_toml.substr(b.resolved_toml.find("\n[")),
            a.resolved_toml.substr(a.resolved_toml.find("\n[")));
  EXPECT_EQ(b.suspension.lattice.collision.tau, a.suspension.lattice.collision.tau);
  ASSERT_EQ(b.spheres.size(), 3u);
  EXPECT_EQ(b.spheres[2].velocity, a.spheres[2].velocity);
}

TEST(CaseConfig, ReferenceFileHasNoUnknownKeyAndEqualsTheDefaults) {
  const auto file = std::filesystem::path(LBMIX_SOURCE_DIR) / "validation" / "cases" / "reference.toml";
  const auto ref = read_case_file(file); // throws (with the unknown key) if reference.toml is off
  const auto def = read_case_string("", "empty.toml");
  const SuspensionConfig sc{};
  const auto& lc = ref.suspension.lattice;
  EXPECT_EQ(lc.size, sc.lattice.size);
  for (int f = 0; f < 6; ++f) {
    EXPECT_EQ(lc.boundaries.faces[f].type, sc.lattice.boundaries.faces[f].type) << f;
    EXPECT_EQ(lc.boundaries.faces[f].velocity, sc.lattice.boundaries.faces[f].velocity) << f;
  }
  EXPECT_EQ(lc.collision.kind, sc.lattice.collision.kind);
  EXPECT_EQ(lc.collision.tau, sc.lattice.collision.tau);
  EXPECT_EQ(lc.collision.magic, sc.lattice.collision.magic);
  EXPECT_EQ(lc.collision.mrt.s_e, sc.lattice.collision.mrt.s_e);
  EXPECT_EQ(lc.collision.mrt.s_eps, sc.lattice.collision.mrt.s_eps);
  EXPECT_EQ(lc.collision.mrt.s_q, sc.lattice.collision.mrt.s_q);
  EXPECT_EQ(lc.collision.mrt.s_pi, sc.lattice.collision.mrt.s_pi);
  EXPECT_EQ(lc.collision.mrt.s_m, sc.lattice.collision.mrt.s_m);
  EXPECT_EQ(lc.prefetch_bytes, sc.lattice.prefetch_bytes);
  EXPECT_EQ(lc.prefetch_bytes, lbm::prefetch_auto);
  EXPECT_EQ(ref.suspension.body_force, sc.body_force);
  EXPECT_EQ(ref.suspension.gravity, sc.gravity);
  EXPECT_EQ(ref.suspension.kernel, sc.kernel);
  EXPECT_EQ(ref.suspension.marker_spacing, sc.marker_spacing);
  EXPECT_EQ(ref.suspension.forcing_iterations, sc.forcing_iterations);
  EXPECT_EQ(ref.suspension.forcing_tolerance, sc.forcing_tolerance);
  EXPECT_EQ(ref.suspension.collision.restitution, sc.collision.restitution);
  EXPECT_EQ(ref.suspension.collision.friction, sc.collision.friction);
  EXPECT_EQ(ref.suspension.lubrication, sc.lubrication);
  EXPECT_EQ(ref.suspension.lubrication_s0_over_a, sc.lubrication_s0_over_a);
  EXPECT_EQ(ref.suspension.lubrication_s1_over_a, sc.lubrication_s1_over_a);
  EXPECT_EQ(ref.suspension.lubrication_reference_radius, sc.lubrication_reference_radius);
  EXPECT_EQ(ref.suspension.lubrication_model, sc.lubrication_model);
  EXPECT_EQ(ref.suspension.integrator, sc.integrator);
  EXPECT_TRUE(ref.spheres.empty());
  EXPECT_FALSE(ref.units.has_value());
  const RunControl rc{};
  EXPECT_EQ(ref.run.steps, rc.steps);
  EXPECT_EQ(ref.run.output_interval, rc.output_interval);
  EXPECT_EQ(ref.run.slice_interval, rc.slice_interval);
  EXPECT_EQ(ref.run.field_interval, rc.field_interval);
  EXPECT_EQ(ref.run.slice_axis, rc.slice_axis);
  EXPECT_EQ(ref.run.slice_index, sc.lattice.size[1] / 2); // the default: the middle plane
  EXPECT_EQ(ref.run.sphere_series_max, rc.sphere_series_max);
  EXPECT_EQ(ref.run.progress_interval_s, rc.progress_interval_s);
  EXPECT_EQ(ref.run.max_fluid_speed, rc.max_fluid_speed);
  // Every key of reference.toml is a key the reader asks for with that value as its default: the
  // resolved configurations of the reference and of an empty file are the same text.
  EXPECT_EQ(ref.resolved_toml.substr(ref.resolved_toml.find("\n[")),
            def.resolved_toml.substr(def.resolved_toml.find("\n[")));
}

// Each bad input: the case text, a part the message must contain (the key), and another (the
// accepted range or the reason).
struct BadCase {
  const char* name;
  const char* text;
  const char* key;
  const char* detail;
};

class BadInput : public ::testing::TestWithParam<BadCase> {};

// One mistake, one message: a value out of range or a missing key is not reported again by the
// checks that use it (a sphere without a position overlapped the walls at -1e6; nu < 0 was shown
// as "nu = 0 gives tau = 0.5").
TEST(CaseConfig, OneMistakeGivesOneProblem) {
  for (const char* text : {"[domain]\nsize = [24, 24, 24]\n[boundaries]\nz_minus = \"wall\"\nz_plus = "
                           "\"wall\"\n[[spheres]]\nradius = 4\n",
                           "[fluid]\nnu = -0.1\n", "[fluid]\ntau = 0.2\n"}) {
    const std::string msg = problem_of(text);
    EXPECT_TRUE(contains(msg, "1 problem in")) << msg;
  }
}

// A command-line override of fluid.nu replaces the file's fluid.tau (and the other way round); both in
// the file stay an error (BadInput nu_and_tau). The resolved case holds the override only.
TEST(CaseConfig, AnOverrideOfNuReplacesTheFilesTau) {
  const auto c = read_case_string("[fluid]\ntau = 0.8\n", "case.toml", {"fluid.nu=0.2"});
  EXPECT_NEAR(c.suspension.lattice.collision.tau, 1.1, 1e-15);
  EXPECT_FALSE(contains(c.resolved_toml, "tau =")) << c.resolved_toml;
  const auto again = read_case_string(c.resolved_toml, "config.toml");
  EXPECT_EQ(again.suspension.lattice.collision.tau, c.suspension.lattice.collision.tau);
  const auto d = read_case_string("[fluid]\nnu = 0.2\n", "case.toml", {"fluid.tau=0.65"});
  EXPECT_EQ(d.suspension.lattice.collision.tau, 0.65);
}

TEST_P(BadInput, IsAnInputErrorNamingTheKey) {
  const auto& b = GetParam();
  const std::string msg = problem_of(b.text);
  ASSERT_FALSE(msg.empty()) << b.name << ": accepted";
  EXPECT_TRUE(contains(msg, b.key)) << b.name << ": " << msg;
  EXPECT_TRUE(contains(msg, b.detail)) << b.name << ": " << msg;
}

const BadCase bad_cases[] = {
    {"unknown_key", "[fluid]\ntau = 0.7\nnu_lattice = 0.1\n", "unknown key 'fluid.nu_lattice'",
     "case.toml:3"},
    {"unknown_section", "[domain]\nsize = [8, 8, 8]\n\n[solver]\nx = 1\n", "unknown key 'solver'",
     "case.toml:"},
    {"unknown_sphere_key", "[[spheres]]\nposition = [16, 16, 16]\nradius = 3\ncolour = 1\n",
     "unknown key 'spheres[0].colour'", "case.toml:4"},
    {"out_of_range", "[ibm]\niterations = 0\n", "ibm.iterations = 0", "[1, 50]"},
    {"wrong_type", "[run]\nsteps = \"many\"\n", "run.steps", "expected an integer"},
    {"not_a_choice", "[fluid]\ncollision = \"lbgk\"\n", "fluid.collision", "\"bgk\", \"trt\", \"mrt\""},
    {"tau_half", "[fluid]\ntau = 0.5\n", "fluid.tau = 0.5", "(0.5, 30]"},
    {"prefetch_word", "[fluid]\nprefetch_bytes = \"fast\"\n", "fluid.prefetch_bytes = \"fast\"",
     "[0, 65536] bytes or \"auto\""},
    {"prefetch_negative", "[fluid]\nprefetch_bytes = -1\n", "fluid.prefetch_bytes = -1", "out of range"},
    {"prefetch_float", "[fluid]\nprefetch_bytes = 256.0\n", "fluid.prefetch_bytes", "has the wrong type"},
    {"prefetch_bool", "[fluid]\nprefetch_bytes = true\n", "fluid.prefetch_bytes", "\"auto\", got"},
    {"nu_zero", "[fluid]\nnu = 0.0\n", "fluid.nu = 0", "(0, 9.83"},
    {"nu_negative", "[fluid]\nnu = -0.1\n", "fluid.nu = -0.1", "out of range"},
    {"nu_beyond_tau_30", "[fluid]\nnu = 10.0\n", "fluid.nu = 10", "tau = 3 nu + 1/2 <= 30"},
    {"tau_beyond_30", "[fluid]\ntau = 30.5\n", "fluid.tau = 30.5", "[0.5, 30]"},
    {"nu_and_tau", "[fluid]\nnu = 0.1\ntau = 0.8\n", "fluid.tau", "both given"},
    {"periodic_with_wall", "[boundaries]\nz_minus = \"wall\"\n", "boundaries.z_plus", "paired"},
    {"velocity_on_periodic_face", "[boundaries]\nx_plus_velocity = [0, 0.01, 0]\n",
     "boundaries.x_plus_velocity", "\"periodic\""},
    {"normal_wall_velocity",
     "[boundaries]\nz_minus = \"wall\"\nz_plus = \"wall\"\nz_plus_velocity = [0.0, 0.0, 0.01]\n",
     "boundaries.z_plus_velocity", "normal"},
    {"wall_too_fast",
     "[boundaries]\nz_minus = \"wall\"\nz_plus = \"wall\"\nz_plus_velocity = [0.5, 0.0, 0.0]\n",
     "boundaries.z_plus_velocity", "[-0.3, 0.3]"},
    {"size_not_whole", "[domain]\nsize = [16, 16.5, 16]\n", "domain.size", "whole number"},
    {"size_too_small", "[domain]\nsize = [2, 16, 16]\n", "domain.size", "[4, 4096]"},
    {"sphere_without_position", "[[spheres]]\nradius = 3\n", "spheres[0].position", "missing required key"},
    {"fixed_sphere_moving",
     "[[spheres]]\nposition = [16, 16, 16]\nradius = 3\nmotion = \"fixed\"\nvelocity = [0.01, 0, 0]\n",
     "spheres[0].velocity", "\"fixed\""},
    {"light_free_sphere", "[[spheres]]\nposition = [16, 16, 16]\nradius = 3\ndensity = 0.2\n",
     "spheres[0].density", "> 0.3"},
    {"light_split_derivative",
     "[particles]\nintegrator = \"split_derivative\"\n[[spheres]]\nposition = [16, 16, 16]\nradius = "
     "3\ndensity = 0.9\n",
     "spheres[0].density", "> 1"},
    {"driven_into_wall",
     "[domain]\nsize = [32, 32, 32]\n[boundaries]\nx_minus = \"wall\"\nx_plus = "
     "\"wall\"\n[[spheres]]\nposition = [16, 16, "
     "16]\nradius = 3\nmotion = \"driven\"\nvelocity = [0.01, 0, 0]\n[run]\nsteps = 2000\n",
     "spheres[0].velocity", "x wall"},
    {"driven_too_fast",
     "[[spheres]]\nposition = [16, 16, 16]\nradius = 5\nmotion = \"driven\"\nangular_velocity = [0, 0, "
     "0.1]\n",
     "spheres[0]", "surface speed"},
    {"lubrication_ranges", "[particles]\nlubrication_model = \"paper\"\ns0_over_a = 0.1\ns1_over_a = 0.2\n",
     "particles.s1_over_a", "below"},
    {"slice_index_outside", "[run]\nslice_axis = \"z\"\nslice_index = 32\n", "run.slice_index = 32",
     "[0, 31]"},
    {"units_incomplete", "[units]\ndx_m = 1e-4\n", "units.dt_s", "missing required key"},
    {"sphere_too_big_for_period", "[[spheres]]\nposition = [16, 16, 16]\nradius = 15\n", "spheres[0].radius",
     "periodic length 32"},
};

INSTANTIATE_TEST_SUITE_P(CaseConfig, BadInput, ::testing::ValuesIn(bad_cases),
                         [](const auto& info) { return std::string(info.param.name); });

// fluid.prefetch_bytes: bytes or "auto" (the default), recorded as given; a continuation may change
// it (where the step looks ahead, never what it computes), so the case identity leaves it out.
TEST(CaseConfig, PrefetchDistanceIsBytesOrAutoAndNotPartOfTheCase) {
  const auto fixed = read_case_string("[fluid]\nprefetch_bytes = 128\n", "fixed.toml");
  EXPECT_EQ(fixed.suspension.lattice.prefetch_bytes, 128);
  EXPECT_TRUE(contains(fixed.resolved_toml, "prefetch_bytes = 128"));
  const auto none = read_case_string("[fluid]\nprefetch_bytes = 0\n", "none.toml");
  EXPECT_EQ(none.suspension.lattice.prefetch_bytes, 0);
  const auto tuned = read_case_string("[fluid]\nprefetch_bytes = \"auto\"\n", "auto.toml");
  EXPECT_EQ(tuned.suspension.lattice.prefetch_bytes, lbm::prefetch_auto);
  EXPECT_TRUE(contains(tuned.resolved_toml, "prefetch_bytes = \"auto\"")) << tuned.resolved_toml;
  const auto back = read_case_string(tuned.resolved_toml, "resolved.toml");
  EXPECT_EQ(back.suspension.lattice.prefetch_bytes, lbm::prefetch_auto);
  EXPECT_EQ(case_identity(fixed.resolved_toml), case_identity(tuned.resolved_toml));
  const auto other = read_case_string("[fluid]\nprefetch_bytes = 128\ntau = 0.7\n", "other.toml");
  EXPECT_NE(case_identity(fixed.resolved_toml), case_identity(other.resolved_toml));
}

TEST(CaseConfig, AllProblemsReportedAtOnce) {
  const std::string msg = problem_of("[fluid]\ntau = 0.4\n[ibm]\nkernel = \"gauss\"\nspacing = 1\n");
  EXPECT_TRUE(contains(msg, "3 problems")) << msg;
  EXPECT_TRUE(contains(msg, "fluid.tau")) << msg;
  EXPECT_TRUE(contains(msg, "ibm.kernel")) << msg;
  EXPECT_TRUE(contains(msg, "unknown key 'ibm.spacing'")) << msg;
}

TEST(CaseConfig, OverlapsNameTheSpheres) {
  const std::string walls = "[boundaries]\nz_minus = \"wall\"\nz_plus = \"wall\"\n";
  // Sphere-sphere: centres 5 apart, radii 3: gap -1.
  std::string msg = problem_of(walls + "[[spheres]]\nposition = [16, 16, 10]\nradius = 3\n"
                                       "[[spheres]]\nposition = [16, 16, 20]\nradius = 3\n"
                                       "[[spheres]]\nposition = [16, 16, 25]\nradius = 3\n");
  EXPECT_TRUE(contains(msg, "spheres[1] and spheres[2] overlap")) << msg;
  EXPECT_FALSE(contains(msg, "spheres[0] and")) << msg;
  // Sphere-wall: the floor is z = -0.5, a sphere of radius 3 needs its centre at z >= 2.5.
  msg = problem_of(walls + "[[spheres]]\nposition = [16, 16, 2.4]\nradius = 3\n");
  EXPECT_TRUE(contains(msg, "spheres[0]")) << msg;
  EXPECT_TRUE(contains(msg, "overlaps the z walls")) << msg;
  EXPECT_TRUE(contains(msg, "[2.5, 28.5]")) << msg;
  EXPECT_EQ(problem_of(walls + "[[spheres]]\nposition = [16, 16, 2.5]\nradius = 3\n"),
            ""); // touching is fine
  // Across a periodic face (x): centres at 1 and 30 are 3 apart through the boundary.
  msg = problem_of(
      "[[spheres]]\nposition = [1, 16, 16]\nradius = 2\n[[spheres]]\nposition = [30, 16, 16]\nradius = 2\n");
  EXPECT_TRUE(contains(msg, "spheres[0] and spheres[1] overlap")) << msg;
}

TEST(CaseConfig, MissingFileIsAnInputErrorNamingIt) {
  try {
    (void)read_case_file("/nonexistent/case.toml");
    FAIL() << "missing file accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/case.toml")) << e.what();
  }
}

TEST(CaseConfig, OverridesApplyAndAreChecked) {
  const auto c = read_case_string("[run]\nsteps = 10\n", "case.toml", {"run.steps=20", "fluid.tau=0.9"});
  EXPECT_EQ(c.run.steps, 20);
  EXPECT_EQ(c.suspension.lattice.collision.tau, 0.9);
  try {
    (void)read_case_string("", "case.toml", {"fluid.tau=0.3"});
    FAIL() << "bad override accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "command-line override")) << e.what();
  }
}

// A tiny run: a fixed sphere in a periodic 16^3 box with a body force, 6 steps.
constexpr const char* tiny_case = R"(
[domain]
size = [16, 16, 16]
[fluid]
tau = 1.0
body_force = [1e-5, 0, 0]
[[spheres]]
position = [7.5, 7.5, 7.5]
radius = 3
input_radius = 2.6
motion = "fixed"
[[spheres]]
position = [7.5, 7.5, 14.5]
radius = 2
input_radius = 1.6
density = 1.5
[run]
steps = 6
output_interval = 2
slice_interval = 3
field_interval = 6
slice_axis = "z"
)";

TEST(RunCase, WritesTheOutputFolder) {
  test::TempDir dir;
  const auto c = read_case_string(tiny_case, "tiny.toml");
  RunCaseOptions o;
  o.output = dir.path() / "out";
  o.json = dir.path() / "figures.json";
  const auto res = run_case(c, o);
  EXPECT_EQ(res.run.status, RunStatus::Completed);
  for (const char* f : {"run.h5", "spheres.xdmf", "slice_z.xdmf", "fluid.xdmf", "summary.json", "config.toml",
                        "checkpoint.h5"})
    EXPECT_TRUE(std::filesystem::exists(o.output / f)) << f;
  EXPECT_EQ(slurp(o.output / "summary.json"), slurp(o.json));
  EXPECT_EQ(slurp(o.output / "config.toml"), c.resolved_toml);
  const std::string summary = slurp(o.json);
  for (const char* k : {"\"steps\": 6", "\"status\": \"ok\"", "\"mlups\"", "\"time_fluid_s\"",
                        "\"time_ibm_s\"", "\"time_particles_s\"", "\"time_ib_forcing_s\"",
                        "\"time_observers_s\"", "\"sphere1_z\"", "\"sphere0_fx\""})
    EXPECT_TRUE(contains(summary, k)) << k << "\n" << summary;

  const auto h5 = H5File::open_read(o.output / "run.h5");
  EXPECT_EQ(h5.read_string_attribute("/", "config"), c.resolved_toml);
  EXPECT_FALSE(h5.read_string_attribute("/", "version").empty());
  // Output at steps 0, 2, 4, 6: four rows; 20 columns per sphere row (step, 6 vectors; no [units]).
  EXPECT_EQ(h5.dims("/series/global")[0], 4u);
  EXPECT_EQ(h5.dims("/series/sphere_000000"), (std::vector<std::size_t>{4, 19}));
  EXPECT_EQ(h5.dims("/series/sphere_000001"), (std::vector<std::size_t>{4, 19}));
  EXPECT_EQ(h5.dims("/spheres/0000000006/ib_force"), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(h5.read<std::int64_t>("/spheres/0000000006/motion", true), (std::vector<std::int64_t>{1, 0}));
  // Slices at 0, 3, 6 (z plane 8: [nz=1][ny][nx][3]); the 3-D field at 0 and 6.
  EXPECT_EQ(h5.dims("/fields/slice_z/0000000003/velocity"), (std::vector<std::size_t>{1, 16, 16, 3}));
  EXPECT_TRUE(h5.exists("/fields/slice_z/0000000006"));
  EXPECT_EQ(h5.dims("/fields/fluid/0000000006/density"), (std::vector<std::size_t>{16, 16, 16}));
  EXPECT_FALSE(h5.exists("/fields/fluid/0000000002"));
  // The fixed sphere stays where it is, with zero velocity; the driving pushes it along +x.
  const auto row = h5.read<double>("/series/sphere_000000");
  EXPECT_EQ(row[3 * 19 + 1], 7.5);  // x at the last row
  EXPECT_EQ(row[3 * 19 + 4], 0.0);  // ux
  EXPECT_GT(row[3 * 19 + 10], 0.0); // fx: drag along the body force
}

TEST(RunCase, NeverOverwritesAnEarlierRun) {
  test::TempDir dir;
  const auto out = dir.path() / "out";
  std::filesystem::create_directories(out);
  std::ofstream(out / "run.h5") << "earlier result";
  auto c = read_case_string(tiny_case, "tiny.toml");
  RunCaseOptions o;
  o.output = out;
  EXPECT_THROW(run_case(c, o), InputError);
  EXPECT_EQ(slurp(out / "run.h5"), "earlier result");
  o.overwrite = true;
  c.run.steps = 1;
  EXPECT_EQ(run_case(c, o).run.status, RunStatus::Completed);
  EXPECT_NE(slurp(out / "run.h5"), "earlier result");
  EXPECT_FALSE(std::filesystem::exists(out / "previous_run")); // removed once the new run completed
}

TEST(RunCase, OverlapIsRejectedBeforeTheFolderIsCreated) {
  test::TempDir dir;
  auto c = read_case_string(tiny_case, "tiny.toml");
  c.spheres[1].position = c.spheres[0].position; // bypass read_case: make_state must catch it
  RunCaseOptions o;
  o.output = dir.path() / "out";
  try {
    run_case(c, o);
    FAIL() << "overlap accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "spheres[0] and spheres[1]")) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.output));
}

TEST(RunCase, RunawayFluidIsCaughtAtTheCheckIntervalAndRecordedInTheSummary) {
  test::TempDir dir;
  // A body force of 0.01 accelerates the fluid by 0.01 per step (periodic box, nothing resists): the
  // check every 2 steps sees a speed above max_fluid_speed = 0.02 by step 4, whatever the output
  // interval (no output before the end here).
  auto c = read_case_string(
      "[domain]\nsize = [8, 8, 8]\n[fluid]\nbody_force = [0.01, 0, 0]\n"
      "[run]\nsteps = 1000\noutput_interval = 0\ncheck_interval = 2\nmax_fluid_speed = 0.02\n",
      "runaway.toml");
  RunCaseOptions o;
  o.output = dir.path() / "out";
  const auto res = run_case(c, o);
  EXPECT_EQ(res.run.status, RunStatus::Failed);
  const std::string summary = slurp(o.output / "summary.json");
  EXPECT_TRUE(contains(summary, "\"status\": \"numerical_failure\"")) << summary;
  EXPECT_TRUE(contains(summary, "\"steps\": 2") || contains(summary, "\"steps\": 4")) << summary;
  EXPECT_TRUE(contains(summary, "max_fluid_speed")) << summary;
  EXPECT_FALSE(std::filesystem::exists(o.output / "checkpoint.h5")); // no checkpoint of a failed state
}

TEST(RunCase, ASphereWithoutInputRadiusGetsTheCalibratedOne) {
  test::TempDir dir;
  ::setenv("LBMIX_CACHE_DIR", dir.path().c_str(), 1);
  auto c = read_case_string(
      "[domain]\nsize = [16, 16, 16]\n[fluid]\ntau = 1.0\n[[spheres]]\nposition = [7.5, 7.5, "
      "7.5]\nradius = 3\n",
      "cal.toml");
  complete_case(c, nullptr);
  // A calibration at tau = 1 (box 12) gives a_g below a by a few tenths of a spacing.
  EXPECT_GT(c.spheres[0].input_radius, 2.3);
  EXPECT_LT(c.spheres[0].input_radius, 2.95);
  EXPECT_EQ(c.suspension.lubrication_reference_radius, 3.0); // a0: the smallest radius
  // A second case at the same viscosity takes it from the cache: the same value, at once.
  auto d = read_case_string(
      "[domain]\nsize = [20, 20, 20]\n[fluid]\ntau = 1.0\n[[spheres]]\nposition = [9.5, 9.5, "
      "9.5]\nradius = 3\n",
      "cal2.toml");
  complete_case(d, nullptr);
  EXPECT_EQ(d.spheres[0].input_radius, c.spheres[0].input_radius);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "calibrations.csv"));
  ::unsetenv("LBMIX_CACHE_DIR");
}

} // namespace
} // namespace lbmix::coupling
