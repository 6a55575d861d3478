#include "coupling/io/flat_json.hpp"
#include "coupling/run/progress.hpp"
#include "coupling/run/timers.hpp"

#include <gtest/gtest.h>
#include <sstream>

namespace lbmix::coupling {
namespace {

TEST(Progress, RateLimitedInWallTime) {
  std::ostringstream os;
  Progress p(&os, 1000, 1e6, 10.0);
  EXPECT_FALSE(p.update_at(0, 0.0, 0.0));   // reference point
  EXPECT_FALSE(p.update_at(10, 0.1, 5.0));  // 5 s < 10 s
  EXPECT_TRUE(p.update_at(100, 1.0, 10.0)); // 10 s: print
  EXPECT_FALSE(p.update_at(150, 1.5, 15.0));
  EXPECT_TRUE(p.update_at(300, 3.0, 20.0));
  std::string line;
  std::istringstream is(os.str());
  std::vector<std::string> lines;
  while (std::getline(is, line))
    lines.push_back(line);
  ASSERT_EQ(lines.size(), 2u);
  // 100 steps of 1e6 nodes in 10 s = 10 MLUPS; ETA = 900 steps at 10 steps/s = 90 s.
  EXPECT_NE(lines[0].find("step 100/1000"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("10.00 MLUPS"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("ETA 0:01:30"), std::string::npos) << lines[0];
  EXPECT_NE(lines[0].find("t = 1 s"), std::string::npos) << lines[0];
  // Second line: 200 steps in 10 s since the last line = 20 MLUPS; mean 15 steps/s -> ETA 700/15 = 47 s.
  EXPECT_NE(lines[1].find("20.00 MLUPS"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("ETA 0:00:47"), std::string::npos) << lines[1];
}

TEST(Progress, NullStreamAndDuration) {
  Progress p(nullptr, 10, 1.0, 0.0);
  p.update_at(0, 0, 0);
  EXPECT_TRUE(p.update_at(5, 0, 1.0));
  EXPECT_EQ(format_duration(3723.0), "1:02:03");
  EXPECT_EQ(format_duration(-1.0), "--");
}

TEST(Timers, AccumulatesPrintsAndWritesJson) {
  Timers t;
  const auto fluid = t.add("fluid"), ibm = t.add("ibm");
  EXPECT_EQ(t.add("fluid"), fluid);
  t.accumulate(fluid, 3.0);
  t.accumulate(fluid, 3.0);
  t.accumulate(ibm, 2.0);
  { auto s = t.scope(ibm); } // measured: tiny but counted
  EXPECT_EQ(t.calls(ibm), 2);
  EXPECT_GE(t.seconds(ibm), 2.0);
  EXPECT_DOUBLE_EQ(t.seconds(fluid), 6.0);
  FlatJson j;
  t.to_json(j, 10.0);
  auto value = [&](const std::string& key) {
    for (const auto& [k, v] : j.entries())
      if (k == key)
        return std::get<double>(v);
    ADD_FAILURE() << "no key " << key;
    return -1.0;
  };
  EXPECT_DOUBLE_EQ(value("time_fluid_s"), 6.0);
  EXPECT_DOUBLE_EQ(value("time_fluid_fraction"), 0.6); // 6 s of the 10 s wall time
  EXPECT_GE(value("time_ibm_s"), 2.0);
  EXPECT_DOUBLE_EQ(value("time_total_s"), 10.0);
  EXPECT_NEAR(value("time_other_s"), 10.0 - 6.0 - value("time_ibm_s"), 1e-12); // round-off of one subtraction
  std::ostringstream os;
  t.print(os, 10.0);
  EXPECT_NE(os.str().find("fluid"), std::string::npos);
  EXPECT_NE(os.str().find("60.00"), std::string::npos) << os.str();
  EXPECT_NE(os.str().find("other"), std::string::npos);
  EXPECT_THROW(t.stop(fluid), std::logic_error);
  t.start(fluid);
  EXPECT_THROW(t.start(fluid), std::logic_error);
  t.stop(fluid);
}

} // namespace
} // namespace lbmix::coupling
