#include "coupling/errors.hpp"
#include "coupling/io/config.hpp"
#include "test_dir.hpp"

#include <fstream>
#include <gtest/gtest.h>

namespace lbmix::coupling {
namespace {

// The message of the InputError thrown by finish(), or "" if it did not throw.
std::string finish_message(ConfigReader& c) {
  try {
    c.finish();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

constexpr const char* example = R"(
[fluid]
nu = 0.003
collision = "trt"

[box]
size = [32, 32, 48]
periodic = true
steps = 1000

[[spheres]]
radius = 6.0
position = [16, 16, 20]

[[spheres]]
radius = 7
position = [16, 16, 35]
)";

enum class Collision { bgk, trt, mrt };

TEST(Config, ReadsTypedValuesAndDefaults) {
  auto c = ConfigReader::from_string(example, "case.toml");
  EXPECT_DOUBLE_EQ(c.get_double("fluid.nu", 0.01, 1e-6, 1.0, "lattice"), 0.003);
  EXPECT_EQ(
      c.get_enum<Collision>("fluid.collision", Collision::bgk,
                            {{"bgk", Collision::bgk}, {"trt", Collision::trt}, {"mrt", Collision::mrt}}),
      Collision::trt);
  const auto size = c.get_vec3("box.size", std::nullopt, 1, 4096, "cells");
  EXPECT_EQ(size[2], 48.0);
  EXPECT_TRUE(c.get_bool("box.periodic", false));
  EXPECT_EQ(c.get_int("box.steps", 10, 0, 1000000), 1000);
  EXPECT_EQ(c.get_int("box.output_every", 100, 1, 1000000), 100); // default
  EXPECT_EQ(c.get_string("output.name", std::string("run")), "run");
  ASSERT_EQ(c.table_count("spheres"), 2u);
  EXPECT_DOUBLE_EQ(c.get_double(ConfigReader::element("spheres", 1, "radius"), std::nullopt, 0.5, 100), 7.0);
  EXPECT_DOUBLE_EQ(c.get_double(ConfigReader::element("spheres", 0, "radius"), std::nullopt, 0.5, 100), 6.0);
  c.get_vec3("spheres[0].position", std::nullopt, -1e6, 1e6);
  c.get_vec3("spheres[1].position", std::nullopt, -1e6, 1e6);
  EXPECT_NO_THROW(c.finish());
  EXPECT_TRUE(c.problems().empty());
}

TEST(Config, UnknownKeyIsReportedByNameWithFileAndSuggestion) {
  auto c = ConfigReader::from_string("[fluid]\nnu = 0.003\nnuu = 0.1\n[extra]\nx = 1\n", "case.toml");
  c.get_double("fluid.nu", 0.01, 1e-6, 1.0);
  const std::string msg = finish_message(c);
  EXPECT_TRUE(contains(msg, "unknown key 'fluid.nuu'")) << msg;
  EXPECT_TRUE(contains(msg, "did you mean 'fluid.nu'")) << msg;
  EXPECT_TRUE(contains(msg, "unknown key 'extra'")) << msg;
  EXPECT_TRUE(contains(msg, "case.toml:3")) << msg; // line of nuu
  EXPECT_FALSE(contains(msg, "'fluid.nu' ")) << msg;
}

TEST(Config, UnknownKeyInsideArrayOfTables) {
  auto c = ConfigReader::from_string("[[spheres]]\nradius = 6\nradious = 7\n", "s.toml");
  for (std::size_t i = 0, n = c.table_count("spheres"); i < n; ++i)
    c.get_double(ConfigReader::element("spheres", i, "radius"), std::nullopt, 0.5, 100);
  const std::string msg = finish_message(c);
  EXPECT_TRUE(contains(msg, "unknown key 'spheres[0].radious'")) << msg;
}

TEST(Config, OutOfRangeMessageNamesKeyValueAndRange) {
  auto c = ConfigReader::from_string("[fluid]\nnu = -0.5\n", "case.toml");
  EXPECT_DOUBLE_EQ(c.get_double("fluid.nu", 0.003, 1e-06, 1.0, "lattice"), 0.003); // default returned
  const std::string msg = finish_message(c);
  EXPECT_TRUE(contains(msg, "fluid.nu = -0.5")) << msg;
  EXPECT_TRUE(contains(msg, "[1e-06, 1] lattice")) << msg;
  EXPECT_TRUE(contains(msg, "case.toml:2")) << msg;
}

TEST(Config, NanIsOutOfRange) {
  auto c = ConfigReader::from_string("x = nan\nv = [1, nan, 2]\n", "t.toml");
  c.get_double("x", 1.0, 0, 10);
  c.get_vec3("v", std::nullopt, 0, 10);
  EXPECT_EQ(c.problems().size(), 2u);
}

TEST(Config, WrongTypesAreReported) {
  auto c =
      ConfigReader::from_string("a = \"abc\"\nb = 1.5\nc = 1\nd = [1, 2]\ne = \"bgkk\"\nf = 3\n", "t.toml");
  c.get_double("a", 0.0, 0, 1);
  c.get_int("b", 0, 0, 10);
  c.get_bool("c", false);
  c.get_vec3("d", std::nullopt, 0, 10);
  c.get_choice("e", std::string("bgk"), {"bgk", "trt"});
  c.get_string("f", std::string("x"));
  ASSERT_EQ(c.problems().size(), 6u);
  const std::string msg = finish_message(c);
  EXPECT_TRUE(contains(msg, "a = \"abc\" has the wrong type: expected a number")) << msg;
  EXPECT_TRUE(contains(msg, "b = 1.5 has the wrong type: expected an integer")) << msg;
  EXPECT_TRUE(contains(msg, "c = 1 has the wrong type: expected true or false")) << msg;
  EXPECT_TRUE(contains(msg, "expected an array of 3 numbers")) << msg;
  EXPECT_TRUE(contains(msg, "e = \"bgkk\" is not one of \"bgk\", \"trt\"")) << msg;
  EXPECT_TRUE(contains(msg, "f = 3 has the wrong type: expected a string")) << msg;
}

TEST(Config, IntegerAcceptedAsDouble) {
  auto c = ConfigReader::from_string("x = 2\n");
  EXPECT_DOUBLE_EQ(c.get_double("x", 0.0, 0, 10), 2.0);
  EXPECT_NO_THROW(c.finish());
}

TEST(Config, MissingRequiredKeyAndNonTableParent) {
  auto c = ConfigReader::from_string("fluid = 3\n", "t.toml");
  c.get_double("box.length", std::nullopt, 0, 1, "m");
  c.get_double("fluid.nu", 0.003, 0, 1);
  const std::string msg = finish_message(c);
  EXPECT_TRUE(contains(msg, "missing required key box.length")) << msg;
  EXPECT_TRUE(contains(msg, "'fluid' is an integer, not a table")) << msg;
}

TEST(Config, CallerErrorsAreReportedTogether) {
  auto c = ConfigReader::from_string("[[spheres]]\nradius = 6\n", "t.toml");
  c.table_count("spheres");
  c.get_double("spheres[0].radius", std::nullopt, 0.5, 100);
  c.add_error("spheres[0].radius", "sphere 0 overlaps the wall z = -0.5");
  const std::string msg = finish_message(c);
  EXPECT_TRUE(contains(msg, "t.toml:2: sphere 0 overlaps the wall")) << msg;
  EXPECT_TRUE(contains(msg, "1 problem in")) << msg;
}

TEST(Config, MissingFileNamesTheFile) {
  try {
    (void)ConfigReader::from_file("/nonexistent/lbmix/case.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "/nonexistent/lbmix/case.toml")) << e.what();
  }
}

TEST(Config, SyntaxErrorNamesFileAndLine) {
  test::TempDir dir;
  const auto file = dir.path() / "bad.toml";
  std::ofstream(file) << "[fluid]\nnu = = 3\n";
  try {
    (void)ConfigReader::from_file(file);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), file.string() + ":2:")) << e.what();
  }
}

TEST(Config, FromFileReadsAndResolvedDumpHasDefaultsAndReparses) {
  test::TempDir dir;
  const auto file = dir.path() / "case.toml";
  std::ofstream(file) << example;
  auto c = ConfigReader::from_file(file);
  c.set_override("fluid.nu=0.004");
  c.set_override("output.name = final");
  EXPECT_DOUBLE_EQ(c.get_double("fluid.nu", 0.01, 1e-6, 1.0), 0.004);
  c.get_choice("fluid.collision", std::string("bgk"), {"bgk", "trt", "mrt"});
  c.get_vec3("box.size", std::nullopt, 1, 4096);
  c.get_bool("box.periodic", false);
  c.get_int("box.steps", 10, 0, 1000000);
  c.get_double("fluid.rho", 1.0, 0.1, 10.0); // default only
  EXPECT_EQ(c.get_string("output.name", std::string("run")), "final");
  const std::string note = "a \"quoted\" \\ word\nand a tab\t";
  c.get_string("output.note", note);
  for (std::size_t i = 0, n = c.table_count("spheres"); i < n; ++i) {
    c.get_double(ConfigReader::element("spheres", i, "radius"), std::nullopt, 0.5, 100);
    c.get_vec3(ConfigReader::element("spheres", i, "position"), std::nullopt, -1e6, 1e6);
    c.get_double(ConfigReader::element("spheres", i, "density_ratio"), 2.5, 0.1, 100);
  }
  c.finish();
  const std::string dump = c.resolved_toml();
  EXPECT_TRUE(contains(dump, "rho = 1.0")) << dump;
  EXPECT_TRUE(contains(dump, "[[spheres]]")) << dump;
  EXPECT_TRUE(contains(dump, "overridden on the command line: fluid.nu")) << dump;
  // The dump is itself a complete configuration: read back, every key is known and equal.
  auto r = ConfigReader::from_string(dump, "resolved.toml");
  EXPECT_DOUBLE_EQ(r.get_double("fluid.nu", std::nullopt, 0, 1), 0.004);
  EXPECT_DOUBLE_EQ(r.get_double("fluid.rho", std::nullopt, 0, 10), 1.0);
  EXPECT_EQ(r.get_choice("fluid.collision", std::nullopt, {"trt"}), "trt");
  r.get_vec3("box.size", std::nullopt, 1, 4096);
  r.get_bool("box.periodic", std::nullopt);
  EXPECT_EQ(r.get_int("box.steps", std::nullopt, 0, 1000000), 1000);
  r.get_string("output.name", std::nullopt);
  EXPECT_EQ(r.get_string("output.note", std::nullopt), note); // escapes survive the dump
  ASSERT_EQ(r.table_count("spheres"), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    r.get_double(ConfigReader::element("spheres", i, "radius"), std::nullopt, 0.5, 100);
    r.get_vec3(ConfigReader::element("spheres", i, "position"), std::nullopt, -1e6, 1e6);
    EXPECT_DOUBLE_EQ(r.get_double(ConfigReader::element("spheres", i, "density_ratio"), std::nullopt, 0, 100),
                     2.5);
  }
  EXPECT_NO_THROW(r.finish());
}

TEST(Config, MalformedOverrideIsInputError) {
  auto c = ConfigReader::from_string("");
  EXPECT_THROW(c.set_override("fluid.nu"), InputError);
  EXPECT_THROW(c.set_override("=3"), InputError);
  EXPECT_THROW(c.set_override("a..b=3"), InputError);
}

} // namespace
} // namespace lbmix::coupling
