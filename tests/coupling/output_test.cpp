#include "coupling/io/checkpoint.hpp"
#include "coupling/errors.hpp"
#include "coupling/io/output.hpp"
#include "coupling/version.hpp"
#include "test_dir.hpp"

#include <cstring>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>
#include <numeric>
#include <sstream>

namespace lbmix::coupling {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream is(p);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

TEST(OutputFolder, CreatesMissingAndAcceptsEmpty) {
  test::TempDir dir;
  const auto f = OutputFolder::create(dir.path() / "a" / "b", false);
  EXPECT_TRUE(std::filesystem::is_directory(f.path()));
  EXPECT_FALSE(f.reused());
  EXPECT_NO_THROW(OutputFolder::create(dir.path() / "a" / "b", false)); // exists but empty
}

TEST(OutputFolder, RefusesNonEmptyAndLeavesFilesUntouched) {
  test::TempDir dir;
  const auto out = dir.path() / "out";
  std::filesystem::create_directories(out);
  std::ofstream(out / "run.h5") << "precious earlier result";
  std::ofstream(out / "notes.txt") << "my notes";
  try {
    (void)OutputFolder::create(out, false);
    FAIL() << "existing output accepted without overwrite";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(out / "run.h5"), "precious earlier result");
  EXPECT_EQ(slurp(out / "notes.txt"), "my notes");
  // With overwrite: accepted, and nothing is deleted by the folder itself.
  const auto f = OutputFolder::create(out, true);
  EXPECT_TRUE(f.reused());
  EXPECT_EQ(slurp(out / "notes.txt"), "my notes");
  EXPECT_EQ(slurp(out / "run.h5"), "precious earlier result");
  // A regular file in the way is refused even with overwrite.
  std::ofstream(dir.path() / "file") << "x";
  EXPECT_THROW((void)OutputFolder::create(dir.path() / "file", true), InputError);
}

TEST(H5File, RoundTripThroughTheCApi) {
  test::TempDir dir;
  const auto path = dir.path() / "t.h5";
  const std::vector<double> field = [] {
    std::vector<double> v(4 * 3 * 2);
    std::iota(v.begin(), v.end(), 0.25);
    return v;
  }();
  {
    auto f = H5File::create(path);
    f.set_attribute("/", "config", "[fluid]\nnu = 0.003\n");
    f.set_attribute("/", "steps", 42LL);
    f.set_attribute("/", "dt", 1.5e-4);
    f.write<double>("/fields/000001/rho", field, {2, 3, 4});
    f.write<double>("/fields/000001/rho32", field, {2, 3, 4}, Stored::float32);
    for (int i = 0; i < 5; ++i) {
      f.append("/series/t", 0.1 * i);
      const std::vector<double> row{0.1 * i, 1.0 * i, -2.0 * i};
      f.append_row("/series/sphere0", row, "t_s,z_m,u_m_s");
    }
  }
  // Read back with the plain C API: what h5py and other tools see.
  const hid_t file = H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  {
    const hid_t ds = H5Dopen2(file, "/fields/000001/rho", H5P_DEFAULT);
    ASSERT_GE(ds, 0);
    const hid_t sp = H5Dget_space(ds);
    hsize_t dims[3];
    ASSERT_EQ(H5Sget_simple_extent_ndims(sp), 3);
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    EXPECT_EQ(dims[0], 2u);
    EXPECT_EQ(dims[1], 3u);
    EXPECT_EQ(dims[2], 4u);
    std::vector<double> back(field.size());
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data());
    EXPECT_EQ(back, field); // stored as double: exact
    H5Sclose(sp);
    H5Dclose(ds);
  }
  {
    const hid_t ds = H5Dopen2(file, "/fields/000001/rho32", H5P_DEFAULT);
    const hid_t t = H5Dget_type(ds);
    EXPECT_EQ(H5Tget_size(t), 4u);
    H5Tclose(t);
    H5Dclose(ds);
  }
  {
    const hid_t ds = H5Dopen2(file, "/series/sphere0", H5P_DEFAULT);
    const hid_t sp = H5Dget_space(ds);
    hsize_t dims[2];
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    EXPECT_EQ(dims[0], 5u);
    EXPECT_EQ(dims[1], 3u);
    std::vector<double> back(15);
    H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, back.data());
    EXPECT_DOUBLE_EQ(back[3 * 4 + 0], 0.1 * 4);
    EXPECT_DOUBLE_EQ(back[3 * 4 + 2], -8.0);
    H5Sclose(sp);
    H5Dclose(ds);
  }
  H5Fclose(file);
  // And through our reader.
  const auto f = H5File::open_read(path);
  EXPECT_EQ(f.read_string_attribute("/", "config"), "[fluid]\nnu = 0.003\n");
  EXPECT_EQ(f.read_int_attribute("/", "steps"), 42);
  EXPECT_EQ(f.read_double_attribute("/", "dt"), 1.5e-4);
  EXPECT_EQ(f.read_string_attribute("/series/sphere0", "columns"), "t_s,z_m,u_m_s");
  const auto t = f.read<double>("/series/t");
  ASSERT_EQ(t.size(), 5u);
  EXPECT_DOUBLE_EQ(t[3], 0.1 * 3);
  const auto r32 = f.read<float>("/fields/000001/rho32");
  EXPECT_EQ(r32[5], static_cast<float>(field[5]));
  EXPECT_THROW((void)f.read<float>("/fields/000001/rho", true),
               InputError); // exact type asked, double stored
  EXPECT_THROW((void)f.read<double>("/nope"), InputError);
}

TEST(H5File, AppendRowRejectsChangedWidth) {
  test::TempDir dir;
  auto f = H5File::create(dir.path() / "t.h5");
  const std::vector<double> a{1, 2, 3}, b{1, 2};
  f.append_row("/s", a);
  EXPECT_THROW(f.append_row("/s", b), std::invalid_argument);
}

TEST(H5File, OpenMissingIsInputError) {
  EXPECT_THROW((void)H5File::open_read("/nonexistent/lbmix.h5"), InputError);
}

TEST(Checkpoint, RoundTripIsBitwise) {
  test::TempDir dir;
  const auto path = dir.path() / "checkpoint.h5";
  // Values that a conversion would damage: denormals, -0, NaN payloads, extremes.
  std::vector<double> f{0.1,
                        -0.0,
                        std::numeric_limits<double>::denorm_min(),
                        std::numeric_limits<double>::max(),
                        std::numeric_limits<double>::quiet_NaN(),
                        1.0 / 3.0};
  std::vector<float> g{0.1f, std::numeric_limits<float>::denorm_min(), -1e30f};
  std::vector<std::int64_t> ids{1, -2, std::numeric_limits<std::int64_t>::max()};
  std::vector<std::uint64_t> rng{0xdeadbeefcafebabeULL, 7};
  {
    CheckpointWriter w(path);
    w.write("populations", f);
    w.write("particles/x", g);
    w.write("particles/id", ids);
    w.write("rng", rng);
    w.write_scalar("step", 123456789LL);
    w.write_scalar("impeller_angle", 1.0 / 7.0);
    w.write_scalar("case", "E4");
    EXPECT_FALSE(std::filesystem::exists(path)); // nothing at the final name before commit
    w.commit();
  }
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "checkpoint.h5.tmp"));
  const CheckpointReader r(path);
  std::vector<double> f2(f.size());
  r.read<double>("populations", f2);
  EXPECT_EQ(std::memcmp(f.data(), f2.data(), f.size() * sizeof(double)), 0);
  const auto g2 = r.read<float>("particles/x");
  ASSERT_EQ(g2.size(), g.size());
  EXPECT_EQ(std::memcmp(g.data(), g2.data(), g.size() * sizeof(float)), 0);
  EXPECT_EQ(r.read<std::int64_t>("particles/id"), ids);
  EXPECT_EQ(r.read<std::uint64_t>("rng"), rng);
  EXPECT_EQ(r.scalar_int("step"), 123456789LL);
  EXPECT_EQ(r.scalar_double("impeller_angle"), 1.0 / 7.0);
  EXPECT_EQ(r.scalar_string("case"), "E4");
  EXPECT_EQ(r.size("populations"), f.size());
  EXPECT_TRUE(r.contains("rng"));
  EXPECT_FALSE(r.contains("nope"));
  // Wrong type or size is refused, not converted.
  EXPECT_THROW((void)r.read<float>("populations"), InputError);
  std::vector<double> small(2);
  EXPECT_THROW(r.read<double>("populations", std::span<double>(small)), InputError);
}

TEST(Checkpoint, UncommittedWriterKeepsThePreviousCheckpoint) {
  test::TempDir dir;
  const auto path = dir.path() / "ck.h5";
  const std::vector<double> a{1, 2, 3}, b{4, 5, 6};
  {
    CheckpointWriter w(path);
    w.write("a", a);
    w.commit();
  }
  {
    CheckpointWriter w(path); // e.g. an exception before commit
    w.write("a", b);
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "ck.h5.tmp"));
  EXPECT_EQ(CheckpointReader(path).read<double>("a"), a);
}

TEST(Xdmf, IndexNamesTheDatasetsAndIsBalanced) {
  XdmfIndex x("run.h5");
  XdmfBlock b;
  b.dims = {4, 3, 2};
  b.center = Center::cell;
  b.attributes.push_back({"rho", {"/fields/fluid/000000/rho"}, false, 4, false});
  b.attributes.push_back(
      {"velocity",
       {"/fields/fluid/000000/u_x", "/fields/fluid/000000/u_y", "/fields/fluid/000000/u_z"},
       true,
       4});
  x.add("fluid", 0.5, b);
  XdmfPoints p{2, "/spheres/000000/position", 8, {{"radius", {"/spheres/000000/radius"}, false, 8, false}}};
  p.attributes.push_back({"velocity", {"/spheres/000000/velocity"}, true, 8, false});
  x.add("spheres", 0.5, p);
  x.add("spheres", 1.0, XdmfPoints{0, "/spheres/000001/position", 8, {}}); // skipped: empty
  const std::string s = x.text();
  EXPECT_NE(s.find("run.h5:/fields/fluid/000000/rho"), std::string::npos) << s;
  EXPECT_NE(s.find("run.h5:/fields/fluid/000000/u_z"), std::string::npos);
  EXPECT_NE(s.find("run.h5:/spheres/000000/position"), std::string::npos);
  EXPECT_NE(s.find("run.h5:/spheres/000000/velocity"), std::string::npos);
  EXPECT_EQ(s.find("/spheres/000001/position"), std::string::npos);
  EXPECT_NE(s.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"3 4 5\""), std::string::npos) << s; // cells+1
  EXPECT_NE(s.find("Dimensions=\"2 3 4 3\""), std::string::npos); // joined vector
  EXPECT_NE(s.find("JOIN($0, $1, $2)"), std::string::npos);
  EXPECT_NE(s.find("TopologyType=\"Polyvertex\" NumberOfElements=\"2\""), std::string::npos);
  EXPECT_NE(s.find("CollectionType=\"Temporal\""), std::string::npos);
  EXPECT_NE(s.find("Center=\"Cell\""), std::string::npos);
  // Cell data: origin shifted by half a cell (z y x order).
  EXPECT_NE(s.find(">-0.5 -0.5 -0.5</DataItem>"), std::string::npos) << s;
  // Well-formed without a parser: every element that opens closes, in order.
  std::vector<std::string> stack;
  for (std::size_t pos = s.find('<'); pos != std::string::npos; pos = s.find('<', pos + 1)) {
    const std::size_t end = s.find('>', pos);
    ASSERT_NE(end, std::string::npos);
    const std::string tag = s.substr(pos + 1, end - pos - 1);
    if (tag[0] == '?' || tag[0] == '!')
      continue;
    const std::string name =
        tag.substr(tag[0] == '/' ? 1 : 0, tag.find_first_of(" />", 1) - (tag[0] == '/' ? 1 : 0));
    if (tag[0] == '/') {
      ASSERT_FALSE(stack.empty()) << tag;
      EXPECT_EQ(stack.back(), name);
      stack.pop_back();
    } else if (tag.back() != '/')
      stack.push_back(name);
  }
  EXPECT_TRUE(stack.empty());
}

TEST(RunOutput, WritesH5XdmfAndSummary) {
  test::TempDir dir;
  const auto folder = OutputFolder::create(dir.path() / "run", false);
  RunOutput out(folder, "[fluid]\nnu = 0.003\n");
  const std::array<std::size_t, 3> n{4, 3, 2};
  std::vector<float> ux(24), uy(24, 1.0f), uz(24, 2.0f), rho(24, 1.0f);
  std::iota(ux.begin(), ux.end(), 0.0f);
  for (long long step = 0; step < 2; ++step) {
    out.write_field<float>("fluid", step, 0.1 * step, XdmfBlock{n, {0, 0, 0}, {1, 1, 1}, Center::cell, {}},
                           {{"rho", {rho}}, {"velocity", {ux, uy, uz}}});
    const auto slice = extract_slice<float>(ux, n, 1, 1);
    out.write_field<float>("slice_y1", step, 0.1 * step,
                           XdmfBlock{{4, 1, 2}, {0, 1, 0}, {1, 1, 1}, Center::cell, {}}, {{"ux", {slice}}},
                           Stored::as_is);
    const std::vector<double> x{1, 2}, y{1, 1}, z{0.5, 1.5}, r{6, 7}, vx{0, 0}, vy{0, 0}, vz{-1, -2};
    out.write_points("spheres", step, 0.1 * step, x, y, z, {{"radius", {r}}, {"velocity", {vx, vy, vz}}});
    const std::vector<double> row{0.1 * static_cast<double>(step), 0.5};
    out.append_series("scalars", row, "t_s,ke");
    out.flush();
  }
  FlatJson j;
  j.set("mlups", 1.5);
  out.write_summary(j);
  EXPECT_TRUE(std::filesystem::exists(folder.file("summary.json")));
  const std::string xml = slurp(folder.file("run.xdmf"));
  EXPECT_NE(xml.find("run.h5:/fields/fluid/000001/velocity_x"), std::string::npos) << xml;
  EXPECT_NE(xml.find("run.h5:/spheres/000001/radius"), std::string::npos) << xml;
  EXPECT_NE(xml.find("run.h5:/fields/slice_y1/000000/ux"), std::string::npos) << xml;
  out.h5().flush();
  const auto& h = out.h5();
  EXPECT_EQ(h.read_string_attribute("/", "code_version"), version_string());
  EXPECT_EQ(h.read_string_attribute("/", "config"), "[fluid]\nnu = 0.003\n");
  EXPECT_EQ(h.dims("/fields/fluid/000000/velocity_x"), (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(h.dims("/spheres/000001/velocity"), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(h.dims("/series/scalars"), (std::vector<std::size_t>{2, 2}));
  const auto v = h.read<double>("/spheres/000001/velocity");
  EXPECT_EQ(v[5], -2.0); // sphere 1, z component: interleaved from SoA
  const auto s = h.read<float>("/fields/slice_y1/000000/ux");
  // Plane y = 1 of ux = idx: x + 4*(1 + 3*z) -> {4,5,6,7,16,17,18,19}.
  EXPECT_EQ(s, (std::vector<float>{4, 5, 6, 7, 16, 17, 18, 19}));
  EXPECT_EQ(h.read_double_attribute("/fields/fluid/000001", "time"), 0.1);
}

} // namespace
} // namespace lbmix::coupling
