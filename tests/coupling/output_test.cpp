#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"
#include "coupling/io/output.hpp"
#include "coupling/version.hpp"
#include "test_dir.hpp"

#include <cstring>
#include <fstream>
#include <gtest/gtest.h>
#include <limits>
#include <numeric>
#include <omp.h>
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
  {
    const auto f = OutputFolder::create(dir.path() / "a" / "b", false);
    EXPECT_TRUE(std::filesystem::is_directory(f.path()));
    EXPECT_FALSE(f.reused());
  }
  EXPECT_NO_THROW(
      OutputFolder::create(dir.path() / "a" / "b", false)); // exists but empty (the lock file aside)
}

TEST(OutputFolder, RefusesNonEmptyAndOverwriteKeepsTheEarlierRunAside) {
  test::TempDir dir;
  const auto out = dir.path() / "out";
  std::filesystem::create_directories(out);
  std::ofstream(out / "run.h5") << "precious earlier result";
  std::ofstream(out / "summary.json") << "{}";
  std::ofstream(out / "notes.txt") << "my notes";
  std::filesystem::create_directories(out / "figures"); // plot_tank.py's: the run's, moved with it
  std::ofstream(out / "figures" / "fig03_height.png") << "old figure";
  try {
    (void)OutputFolder::create(out, false);
    FAIL() << "existing output accepted without overwrite";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(out.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--overwrite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(out / "run.h5"), "precious earlier result");
  // With overwrite: the run's files move into previous_run/ (nothing truncated or deleted), the
  // user's notes stay; discard_previous() (after a completed run) removes them.
  {
    const auto f = OutputFolder::create(out, true);
    EXPECT_TRUE(f.reused());
    EXPECT_FALSE(std::filesystem::exists(out / "run.h5"));
    EXPECT_FALSE(std::filesystem::exists(out / "summary.json"));
    EXPECT_EQ(slurp(out / "previous_run" / "run.h5"), "precious earlier result");
    EXPECT_EQ(slurp(out / "previous_run" / "figures" / "fig03_height.png"), "old figure");
    EXPECT_FALSE(std::filesystem::exists(out / "figures"));
    EXPECT_EQ(slurp(out / "notes.txt"), "my notes");
    f.discard_previous();
    EXPECT_FALSE(std::filesystem::exists(out / "previous_run"));
  }
  // Two runs with overwrite that do not complete, one after the other: previous_run/ keeps the last
  // complete results (the first unfinished run's files are replaced by the second's, not moved over
  // them); a completed run removes it.
  std::ofstream(out / "run.h5") << "complete result";
  {
    const auto f = OutputFolder::create(out, true);
    EXPECT_EQ(slurp(out / "previous_run" / "run.h5"), "complete result");
    std::ofstream(out / "run.h5") << "unfinished 1";
    std::ofstream(out / "checkpoint.h5") << "unfinished 1";
  } // dies before discard_previous()
  {
    const auto f = OutputFolder::create(out, true);
    EXPECT_TRUE(f.reused());
    EXPECT_EQ(slurp(out / "previous_run" / "run.h5"), "complete result");
    EXPECT_FALSE(std::filesystem::exists(out / "previous_run" / "checkpoint.h5"));
    EXPECT_FALSE(std::filesystem::exists(out / "run.h5"));
    EXPECT_FALSE(std::filesystem::exists(out / "checkpoint.h5"));
    EXPECT_EQ(slurp(out / "notes.txt"), "my notes");
    std::ofstream(out / "run.h5") << "unfinished 2";
  }
  {
    const auto f = OutputFolder::create(out, true);
    EXPECT_EQ(slurp(out / "previous_run" / "run.h5"), "complete result");
    std::ofstream(out / "run.h5") << "complete 3";
    f.discard_previous();
  }
  EXPECT_FALSE(std::filesystem::exists(out / "previous_run"));
  EXPECT_EQ(slurp(out / "run.h5"), "complete 3");
  // A regular file in the way is refused even with overwrite.
  std::ofstream(dir.path() / "file") << "x";
  EXPECT_THROW((void)OutputFolder::create(dir.path() / "file", true), InputError);
}

TEST(OutputFolder, AFolderBeingWrittenIsRefused) {
  test::TempDir dir;
  const auto out = dir.path() / "out";
  const auto first = OutputFolder::create(out, false); // holds the lock
  std::ofstream(out / "run.h5") << "live";
  for (bool overwrite : {false, true}) {
    try {
      (void)OutputFolder::create(out, overwrite);
      FAIL() << "a locked folder was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("being written by another run"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)OutputFolder::open_existing(out), InputError);
  EXPECT_EQ(slurp(out / "run.h5"), "live");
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

// Each array's checksum: a committed checkpoint verifies; one bit flipped inside an array's data on
// disk, or the array removed, is refused as corrupt; a file without checksums (written before
// them) is read as before. The checksum is independent of the thread count (blocks of 16 MiB).
TEST(Checkpoint, ACorruptArrayIsRefused) {
  test::TempDir dir;
  const auto path = dir.path() / "checkpoint.h5";
  std::vector<double> f(5000);
  for (std::size_t i = 0; i < f.size(); ++i)
    f[i] = 1.0 + 1e-3 * double(i); // a pattern to find in the file
  const std::vector<std::uint64_t> rng{0xdeadbeefcafebabeULL, 7};
  {
    CheckpointWriter w(path);
    w.write("fluid/f05", f);
    w.write("rng", rng);
    w.write_scalar("step", 10LL);
    w.commit();
  }
  EXPECT_NO_THROW(CheckpointReader(path).verify());
  std::string bytes = slurp(path);
  std::string pattern(reinterpret_cast<const char*>(f.data() + 2000), 8 * sizeof(double));
  const auto at = bytes.find(pattern);
  ASSERT_NE(at, std::string::npos);
  bytes[at + 13] = char(bytes[at + 13] ^ 0x10); // one bit of f[2001]
  { std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes; }
  try {
    CheckpointReader(path).verify();
    FAIL() << "a flipped bit was not noticed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fluid/f05"), std::string::npos) << e.what();
  }
  {
    auto h = H5File::open_rw(path);
    h.remove("/rng");
  }
  EXPECT_THROW(CheckpointReader(path).verify(), InputError);
  // No checksums at all: nothing to verify.
  {
    auto h = H5File::create(dir.path() / "old.h5");
    h.write<double>("/fluid/f05", f, {f.size()});
  }
  EXPECT_NO_THROW(CheckpointReader(dir.path() / "old.h5").verify());
  // The same value on 1 and 2 threads over several blocks, and a change of any one word changes it.
  std::vector<std::uint64_t> big((std::size_t(3) << 21) + 5, 0);
  for (std::size_t i = 0; i < big.size(); ++i)
    big[i] = i * 0x9e3779b97f4a7c15ull;
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto h1 = checkpoint_checksum(big.data(), big.size() * 8);
  omp_set_num_threads(2);
  const auto h2 = checkpoint_checksum(big.data(), big.size() * 8);
  omp_set_num_threads(saved);
  EXPECT_EQ(h1, h2);
  for (const std::size_t i : {std::size_t(0), std::size_t(1) << 21, big.size() - 1}) {
    big[i] ^= 1;
    EXPECT_NE(checkpoint_checksum(big.data(), big.size() * 8), h1) << i;
    big[i] ^= 1;
  }
  EXPECT_NE(checkpoint_checksum(big.data(), big.size() * 8 - 1), h1); // the length counts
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

// Every element that opens closes, in order (well-formed without a parser).
void expect_balanced(const std::string& s) {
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

TEST(Xdmf, GridsNameTheDatasetsWithVectorsAsOneDataset) {
  XdmfBlock b;
  b.dims = {4, 3, 2};
  b.center = Center::cell;
  b.attributes.push_back({"rho", "/fields/fluid/0000000000/rho", false, 4, false});
  b.attributes.push_back({"velocity", "/fields/fluid/0000000000/velocity", true, 4, false});
  const std::string g = xdmf_grid("fluid_0", 0.5, b, "run.h5");
  EXPECT_NE(g.find("run.h5:/fields/fluid/0000000000/rho"), std::string::npos) << g;
  EXPECT_NE(g.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"3 4 5\""), std::string::npos) << g; // cells+1
  EXPECT_NE(g.find("Dimensions=\"2 3 4 3\""), std::string::npos); // one vector
  EXPECT_EQ(g.find("Function"), std::string::npos);               // no JOIN: ParaView's readers skip it
  EXPECT_NE(g.find("Center=\"Cell\""), std::string::npos);
  EXPECT_NE(g.find(">-0.5 -0.5 -0.5</DataItem>"), std::string::npos) << g; // origin shifted by half a cell
  XdmfPoints p{
      2, "/spheres/0000000000/position", 8, {{"radius", "/spheres/0000000000/radius", false, 8, false}}};
  p.attributes.push_back({"id", "/spheres/0000000000/id", false, 8, true});
  const std::string q = xdmf_grid("spheres_0", 0.5, p, "run.h5");
  EXPECT_NE(q.find("TopologyType=\"Polyvertex\" NumberOfElements=\"2\""), std::string::npos) << q;
  EXPECT_NE(q.find("NumberType=\"Int\""), std::string::npos) << q;
  expect_balanced(g);
  expect_balanced(q);
}

TEST(Xdmf, SeriesFileAppendsAndRewritesToTheSameText) {
  test::TempDir dir;
  XdmfBlock b;
  b.dims = {2, 2, 2};
  b.attributes.push_back({"rho", "/r", false, 4, false});
  std::vector<std::string> grids;
  XdmfSeriesFile f(dir.path() / "fluid.xdmf", "fluid");
  EXPECT_FALSE(std::filesystem::exists(f.path())); // no file for an empty collection
  for (int k = 0; k < 5; ++k) {
    grids.push_back(xdmf_grid("fluid_" + std::to_string(k), k, b, "run.h5"));
    f.append(grids.back());
    const std::string text = slurp(f.path());
    expect_balanced(text);
    EXPECT_NE(text.find("CollectionType=\"Temporal\""), std::string::npos);
  }
  const std::string appended = slurp(f.path());
  XdmfSeriesFile g(dir.path() / "other.xdmf", "fluid");
  g.rewrite(grids);
  EXPECT_EQ(slurp(g.path()), appended);
  g.rewrite({grids[0], grids[1]}); // a resumed run drops later levels
  EXPECT_EQ(g.levels(), 2u);
  g.append(grids[2]);
  XdmfSeriesFile h(dir.path() / "three.xdmf", "fluid");
  h.rewrite({grids[0], grids[1], grids[2]});
  EXPECT_EQ(slurp(g.path()), slurp(h.path()));
}

TEST(RunOutput, WritesH5XdmfAndSummaryWithUnits) {
  test::TempDir dir;
  const auto folder = OutputFolder::create(dir.path() / "run", false);
  const Units units(1e-3, 1e-4, 1000.0, 1e-6);
  auto out = RunOutput::create(folder, units, {{"config", "[fluid]\nnu = 0.003\n"}});
  const std::array<std::size_t, 3> n{4, 3, 2};
  std::vector<float> ux(24), uy(24, 1.0f), uz(24, 2.0f), rho(24, 1.0f);
  std::iota(ux.begin(), ux.end(), 0.0f);
  for (long long step = 0; step < 3; ++step) {
    out->write_field<float>(
        "fluid", step, XdmfBlock{n, {0, 0, 0}, {1, 1, 1}, Center::cell, {}},
        {{"rho", {rho}, Quantity::density}, {"velocity", {ux, uy, uz}, Quantity::velocity}}, true);
    const auto slice = extract_slice<float>(ux, n, 1, 1);
    out->write_field<float>("slice_y", step, XdmfBlock{{4, 1, 2}, {0, 1, 0}, {1, 1, 1}, Center::cell, {}},
                            {{"ux", {slice}, Quantity::velocity}}, false, Stored::as_is);
    out->write_points("spheres", step, {1, 1, 0.5, 2, 1, 1.5},
                      {{"radius", {6, 7}, 1, Quantity::length, false, ""},
                       {"id", {10, 11}, 1, Quantity::dimensionless, true, ""},
                       {"velocity", {0, 0, -1, 0, 0, -2}, 3, Quantity::velocity, false, ""}});
    out->append_series("scalars", {double(step), 0.5}, "step,ke", {Quantity::time, Quantity::energy});
    out->append_series("timed", {double(step), 0.1 * double(step), 2.0}, "step,t_s,x",
                       {Quantity::time, Quantity::dimensionless, Quantity::length});
    out->commit();
    // After every commit run.h5 is a complete file holding this step (readers need no lock).
    EXPECT_EQ(H5File::open_read(folder.file("run.h5")).dims("/series/scalars")[0], std::size_t(step + 1));
  }
  FlatJson j;
  j.set("mlups", 1.5);
  out->write_summary(j);
  EXPECT_TRUE(std::filesystem::exists(folder.file("summary.json")));
  for (const char* x : {"fluid.xdmf", "slice_y.xdmf", "spheres.xdmf"})
    expect_balanced(slurp(folder.file(x)));
  const std::string fx = slurp(folder.file("fluid.xdmf"));
  EXPECT_NE(fx.find("fields/fluid_0000000002.h5:/velocity"), std::string::npos) << fx;
  EXPECT_NE(slurp(folder.file("spheres.xdmf")).find("run.h5:/spheres/0000000001/radius"), std::string::npos);
  const auto h = H5File::open_read(folder.file("run.h5"));
  EXPECT_EQ(h.read_string_attribute("/", "code_version"), version_string());
  EXPECT_EQ(h.read_string_attribute("/", "config"), "[fluid]\nnu = 0.003\n");
  // The 3-D field through the external link; vectors as [nz][ny][nx][3].
  EXPECT_EQ(h.dims("/fields/fluid/0000000000/velocity"), (std::vector<std::size_t>{2, 3, 4, 3}));
  EXPECT_EQ(h.read_string_attribute("/fields/fluid/0000000000/velocity", "units"), "lattice: dx/dt");
  EXPECT_EQ(h.read_double_attribute("/fields/fluid/0000000000/velocity", "to_si"), 10.0); // dx/dt
  EXPECT_EQ(h.read_string_attribute("/spheres/0000000001/radius", "units"), "lattice: dx");
  EXPECT_EQ(h.read_string_attribute("/spheres/0000000001/radius", "si_units"), "m");
  EXPECT_EQ(h.read_string_attribute("/series/scalars", "units"), "lattice: dt,lattice: rho_f dx^5/dt^2");
  EXPECT_EQ(h.read_string_attribute("/series/scalars", "si_units"), "s,J");
  // A t_s column is already in seconds: its unit says so and its factor is 1.
  EXPECT_EQ(h.read_string_attribute("/series/timed", "units"), "lattice: dt,SI: s,lattice: dx");
  EXPECT_EQ(h.read_string_attribute("/series/timed", "si_units"), "s,s,m");
  // The array order and placement of field elements are stated on each dataset and on the file.
  EXPECT_EQ(
      h.read_string_attribute("/fields/fluid/0000000000/velocity", "array_order").rfind("[z][y][x][3]", 0),
      0u);
  EXPECT_EQ(h.read_string_attribute("/fields/slice_y/0000000000/ux", "array_order").rfind("[z][y][x] ", 0),
            0u);
  EXPECT_NE(h.read_string_attribute("/", "array_order").find("[z][y][x]"), std::string::npos);
  EXPECT_EQ(h.dims("/spheres/0000000001/velocity"), (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(h.read<std::int64_t>("/spheres/0000000002/id", true), (std::vector<std::int64_t>{10, 11}));
  const auto v = h.read<double>("/spheres/0000000001/velocity");
  EXPECT_EQ(v[5], -2.0);
  const auto s = h.read<float>("/fields/slice_y/0000000000/ux");
  // Plane y = 1 of ux = idx: x + 4*(1 + 3*z) -> {4,5,6,7,16,17,18,19}.
  EXPECT_EQ(s, (std::vector<float>{4, 5, 6, 7, 16, 17, 18, 19}));
  EXPECT_EQ(h.read_int_attribute("/fields/slice_y/0000000001", "step"), 1);
  EXPECT_DOUBLE_EQ(h.read_double_attribute("/fields/slice_y/0000000001", "time_s"), 1e-4);
}

TEST(RunOutput, ResumeDropsWhatCameAfterTheCheckpointAndAppendsAsBefore) {
  test::TempDir dir;
  const auto path = dir.path() / "run";
  auto write_step = [](RunOutput& o, long long step) {
    std::vector<float> rho(8, float(step));
    o.write_field<float>("fluid", step, XdmfBlock{{2, 2, 2}, {0, 0, 0}, {1, 1, 1}, Center::cell, {}},
                         {{"rho", {rho}, Quantity::density}}, true);
    o.write_points("spheres", step, {0, 0, double(step)}, {{"radius", {1}, 1, Quantity::length, false, ""}});
    o.append_series("global", {double(step), 2.0 * double(step)}, "step,x",
                    {Quantity::time, Quantity::length});
    o.commit();
  };
  {
    const auto folder = OutputFolder::create(path, false);
    auto out = RunOutput::create(folder, std::nullopt, {});
    for (long long k = 0; k <= 6; ++k)
      write_step(*out, k);
  }
  const std::string straight = slurp(path / "spheres.xdmf");
  // A run killed after step 6 whose checkpoint was at step 3: continue from there.
  {
    const auto folder = OutputFolder::open_existing(path);
    auto out = RunOutput::resume(folder, std::nullopt, 3);
    {
      // (closed before the writes: one process cannot hold an HDF5 file open read-only and also
      // write it, and the next commits recycle this file as the shadow)
      const auto h = H5File::open_read(path / "run.h5");
      EXPECT_EQ(h.dims("/series/global")[0], 4u);
      EXPECT_FALSE(h.exists("/spheres/0000000004"));
      EXPECT_FALSE(h.exists("/fields/fluid/0000000005"));
    }
    EXPECT_FALSE(std::filesystem::exists(path / "fields" / "fluid_0000000005.h5"));
    EXPECT_TRUE(std::filesystem::exists(path / "fields" / "fluid_0000000003.h5"));
    EXPECT_NE(slurp(path / "spheres.xdmf").find("spheres_3"), std::string::npos);
    EXPECT_EQ(slurp(path / "spheres.xdmf").find("spheres_4"), std::string::npos);
    for (long long k = 4; k <= 6; ++k)
      write_step(*out, k);
  }
  EXPECT_EQ(slurp(path / "spheres.xdmf"), straight);
  const auto h = H5File::open_read(path / "run.h5");
  EXPECT_EQ(h.read<double>("/series/global"),
            (std::vector<double>{0, 0, 1, 2, 2, 4, 3, 6, 4, 8, 5, 10, 6, 12}));
  EXPECT_EQ(h.read<float>("/fields/fluid/0000000006/rho"), std::vector<float>(8, 6.0f));
}

} // namespace
} // namespace lbmix::coupling
