// Restart equivalence and thread-count independence of a coupled run (style.md #9, #11; the
// run-driver issue): a case with walls, free spheres that collide, lubrication active and a driven
// rotating sphere, large enough (5 spheres with 5000+ markers, 40 960 cells) that the IB and lattice
// loops run in parallel. 2N steps straight must equal N steps + checkpoint + resume + N steps, and a
// run on 1 thread must equal one on 2 threads: every dataset of run.h5 bit for bit, and every figure
// of summary.json but the timings.
#include "coupling/errors.hpp"
#include "coupling/io/h5.hpp"
#include "coupling/scenarios/box.hpp"
#include "test_dir.hpp"

#include <cstring>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <omp.h>
#include <regex>
#include <sstream>

namespace lbmix::coupling {
namespace {

constexpr const char* kCase = R"(
[domain]
size = [32, 32, 40]
[boundaries]
x_minus = "wall"
x_plus = "wall"
y_minus = "wall"
y_plus = "wall"
z_minus = "wall"
z_plus = "wall"
[fluid]
nu = 0.05
[ibm]
marker_spacing = 0.5
[particles]
gravity = [0, 0, -1e-3]
[[spheres]]   # two free spheres launched at each other
position = [9.0, 15.5, 30.0]
velocity = [0.03, 0, 0]
radius = 5
input_radius = 4.6
density = 1.5
[[spheres]]
position = [21.0, 15.5, 30.0]
velocity = [-0.03, 0, 0]
radius = 5
input_radius = 4.6
density = 1.5
[[spheres]]   # a heavy sphere dropped onto the next one: they collide within the run
position = [9.0, 15.5, 15.6]
velocity = [0, 0, -0.03]
radius = 5
input_radius = 4.6
density = 4.0
[[spheres]]   # near the floor: wall lubrication
position = [9.0, 15.5, 5.2]
radius = 5
input_radius = 4.6
density = 2.5
[[spheres]]   # driven, rotating
position = [22.0, 15.5, 12.0]
angular_velocity = [0, 0.004, 0.002]
radius = 5
input_radius = 4.6
motion = "driven"
[run]
steps = 120
output_interval = 20
slice_interval = 30
field_interval = 60
check_interval = 10
)";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

void collect(const H5File& f, const std::string& group, std::map<std::string, std::vector<double>>& out) {
  for (const auto& name : f.children(group)) {
    const std::string p = (group == "/" ? "" : group) + "/" + name;
    if (f.is_group(p))
      collect(f, p, out);
    else if (f.exists(p))
      try {
        out[p] = f.read<double>(p);
      } catch (const std::exception&) {
        collect(f, p, out); // an external link to a field file: its root is a group
      }
  }
}

// Every dataset of run.h5 (fields through their links), as doubles (exact for the stored types).
std::map<std::string, std::vector<double>> datasets(const std::filesystem::path& run) {
  std::map<std::string, std::vector<double>> out;
  const auto f = H5File::open_read(run / "run.h5");
  collect(f, "/", out);
  return out;
}

// summary.json without the timings and the run's own bookkeeping.
std::string figures(const std::filesystem::path& run) {
  std::stringstream in(slurp(run / "summary.json")), out;
  std::string line;
  const std::regex timing("\"(time_[a-z_]*|wall_s|mlups|step_wall_s|steps_run|resumed|output)\"");
  while (std::getline(in, line))
    if (!std::regex_search(line, timing))
      out << line << '\n';
  return out.str();
}

void expect_same_output(const std::filesystem::path& a, const std::filesystem::path& b) {
  const auto da = datasets(a), db = datasets(b);
  ASSERT_GT(da.size(), 20u);
  ASSERT_EQ(da.size(), db.size());
  for (const auto& [path, va] : da) {
    ASSERT_TRUE(db.count(path)) << path;
    const auto& vb = db.at(path);
    ASSERT_EQ(va.size(), vb.size()) << path;
    for (std::size_t i = 0; i < va.size(); ++i)
      ASSERT_EQ(std::memcmp(&va[i], &vb[i], sizeof(double)), 0)
          << path << "[" << i << "]: " << va[i] << " vs " << vb[i];
  }
  EXPECT_EQ(figures(a), figures(b));
  EXPECT_EQ(slurp(a / "spheres.xdmf"), slurp(b / "spheres.xdmf"));
  EXPECT_EQ(slurp(a / "fluid.xdmf"), slurp(b / "fluid.xdmf"));
}

RunCaseResult run(const std::filesystem::path& out, long long steps, bool resume) {
  auto c = read_case_string(kCase, "restart.toml", {"run.steps=" + std::to_string(steps)});
  RunCaseOptions o;
  o.output = out;
  o.resume = resume;
  return run_case(c, o);
}

TEST(Restart, TwoNStepsEqualNStepsCheckpointResumeNSteps) {
  test::TempDir dir;
  ASSERT_EQ(run(dir.path() / "straight", 120, false).run.status, RunStatus::Completed);
  ASSERT_EQ(run(dir.path() / "split", 60, false).run.status, RunStatus::Completed);
  const auto r = run(dir.path() / "split", 120, true);
  ASSERT_EQ(r.run.status, RunStatus::Completed);
  EXPECT_EQ(r.run.steps_run, 60);
  // The free spheres met and the lubrication acted: the test covers what it claims.
  const auto f = H5File::open_read(dir.path() / "straight" / "run.h5");
  const auto g = f.read<double>("/series/global");
  double sphere_events = 0;
  for (std::size_t row = 0; row < g.size() / 10; ++row)
    sphere_events += g[row * 10 + 8];
  EXPECT_GE(sphere_events, 1.0);
  const auto lub = f.read<double>("/spheres/0000000120/lubrication_force");
  EXPECT_NE(lub[3 * 3 + 2], 0.0); // sphere 3: under the dropped one, on the floor
  expect_same_output(dir.path() / "straight", dir.path() / "split");
  // config.toml holds the continuation's case (steps raised to 120), as run.h5's attribute does.
  EXPECT_EQ(slurp(dir.path() / "split" / "config.toml"), slurp(dir.path() / "straight" / "config.toml"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "split" / ".config.toml.tmp"));
}

TEST(Restart, ResumedRunRefusesAnotherCase) {
  test::TempDir dir;
  ASSERT_EQ(run(dir.path() / "a", 20, false).run.status, RunStatus::Completed);
  auto c = read_case_string(kCase, "restart.toml", {"run.steps=40", "fluid.nu=0.06"});
  RunCaseOptions o;
  o.output = dir.path() / "a";
  o.resume = true;
  try {
    run_case(c, o);
    FAIL() << "a checkpoint of another case was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another case"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nu"), std::string::npos) << e.what();
  }
  EXPECT_EQ(H5File::open_read(dir.path() / "a" / "run.h5").dims("/series/global")[0], 2u); // untouched
}

// A checkpoint written before fluid.prefetch_bytes left the case identity (its identity holds
// `prefetch_bytes = 256`, as every box case's did) is still this case's: the stored identity is
// compared as this build computes it (DriverConfig::normalise_identity). Another value of a key
// that stays in the identity is still refused after that.
TEST(Restart, ACheckpointFromBeforeAKeyLeftTheIdentityIsAccepted) {
  test::TempDir dir;
  ASSERT_EQ(run(dir.path() / "a", 20, false).run.status, RunStatus::Completed);
  const auto ck = dir.path() / "a" / "checkpoint.h5";
  std::string id = H5File::open_read(ck).read_string_attribute("/", "identity");
  const auto fluid = id.find("[fluid]\n");
  ASSERT_NE(fluid, std::string::npos) << id;
  ASSERT_EQ(id.find("prefetch_bytes"), std::string::npos) << id;
  std::string old_id = id.substr(0, fluid + 8); // (append: GCC 12 warns on insert, -Wrestrict)
  old_id.append("prefetch_bytes = 256\n").append(id, fluid + 8);
  id = old_id;
  H5File::open_rw(ck).set_attribute("/", "identity", id);
  const auto r = run(dir.path() / "a", 40, true);
  EXPECT_EQ(r.run.status, RunStatus::Completed);
  EXPECT_EQ(r.run.steps_run, 20);
  // The old identity with another viscosity: refused, naming it.
  const auto nu = id.find("nu = ");
  ASSERT_NE(nu, std::string::npos);
  std::string other = id.substr(0, nu + 5);
  other.append("9").append(id, nu + 5);
  H5File::open_rw(ck).set_attribute("/", "identity", other);
  try {
    run(dir.path() / "a", 60, true);
    FAIL() << "a checkpoint of another viscosity was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another case"), std::string::npos) << e.what();
  }
}

TEST(Threads, OneAndTwoThreadsGiveTheSameBits) {
  test::TempDir dir;
  const int before = omp_get_max_threads();
  omp_set_num_threads(1);
  ASSERT_EQ(run(dir.path() / "t1", 40, false).run.status, RunStatus::Completed);
  omp_set_num_threads(2);
  ASSERT_EQ(run(dir.path() / "t2", 40, false).run.status, RunStatus::Completed);
  omp_set_num_threads(before);
  expect_same_output(dir.path() / "t1", dir.path() / "t2");
}

} // namespace
} // namespace lbmix::coupling
