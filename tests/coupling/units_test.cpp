#include "coupling/errors.hpp"
#include "coupling/io/units.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>
#include <sstream>

namespace lbmix::coupling {
namespace {

// Round trips go through one multiplication and one division: a few ulps.
constexpr double round_trip_tol = 1e-14;

TEST(Units, RoundTripsEveryQuantity) {
  const Units u(1e-3, 2e-5, 970.0, 3.85e-4);
  for (auto q :
       {Quantity::length, Quantity::time, Quantity::frequency, Quantity::velocity, Quantity::acceleration,
        Quantity::density, Quantity::mass, Quantity::force, Quantity::torque, Quantity::force_density,
        Quantity::pressure, Quantity::kinematic_viscosity, Quantity::dynamic_viscosity}) {
    const double si = 0.123;
    EXPECT_NEAR(u.to_si(q, u.to_lattice(q, si)), si, round_trip_tol * si) << si_unit(q);
  }
}

TEST(Units, ScalesFollowDimensionalAnalysis) {
  const double dx = 2e-3, dt = 5e-4, rho = 1000;
  const Units u(dx, dt, rho, 1e-3);
  // Each scale is an exact product of dx, dt, rho; compared to the textbook formula to round-off.
  EXPECT_DOUBLE_EQ(u.scale(Quantity::velocity), dx / dt);
  EXPECT_DOUBLE_EQ(u.scale(Quantity::acceleration), dx / (dt * dt));
  EXPECT_DOUBLE_EQ(u.scale(Quantity::force), rho * std::pow(dx, 4) / (dt * dt));
  EXPECT_DOUBLE_EQ(u.scale(Quantity::torque), rho * std::pow(dx, 5) / (dt * dt));
  EXPECT_DOUBLE_EQ(u.scale(Quantity::mass), rho * std::pow(dx, 3));
  EXPECT_DOUBLE_EQ(u.scale(Quantity::kinematic_viscosity), dx * dx / dt);
  EXPECT_DOUBLE_EQ(u.scale(Quantity::dynamic_viscosity), rho * dx * dx / dt);
  // Force = mass * acceleration and force density = force / volume, dimensionally.
  EXPECT_DOUBLE_EQ(u.scale(Quantity::force), u.scale(Quantity::mass) * u.scale(Quantity::acceleration));
  EXPECT_DOUBLE_EQ(u.scale(Quantity::force_density) * std::pow(dx, 3), u.scale(Quantity::force));
}

TEST(Units, FromPhysicalInputs) {
  // ten Cate E1: nu = mu/rho = 0.373/970; 100 mm by 100 cells; tau = 0.8 -> nu_lat = 0.1.
  const double nu = 0.373 / 970.0;
  const Units u = Units::from_tau(0.1, 100, nu, 0.8, 970.0);
  EXPECT_DOUBLE_EQ(u.dx(), 1e-3);
  EXPECT_NEAR(u.nu_lattice(), 0.1, 1e-15); // (0.8 - 0.5)/3 through one division and product
  EXPECT_NEAR(u.tau(), 0.8, 1e-15);
  EXPECT_NEAR(u.dt(), 0.1 * 1e-6 / nu, 1e-18); // dt = nu_lat dx^2 / nu (~2.6e-4 s), to round-off
  // The same Δt given directly gives the same τ.
  const Units v = Units::from_time_step(0.1, 100, nu, u.dt(), 970.0);
  EXPECT_NEAR(v.tau(), 0.8, 1e-14);
  const Units w = Units::from_lattice_viscosity(0.1, 100, nu, 0.1, 970.0);
  EXPECT_DOUBLE_EQ(w.dt(), u.dt());
  // Velocity: 0.038 m/s in lattice units is u * dt/dx.
  EXPECT_NEAR(u.velocity(0.038), 0.038 * u.dt() / u.dx(), 1e-15);
}

TEST(Units, TauAtOrBelowHalfIsRejectedNamingTheQuantity) {
  try {
    (void)Units::from_tau(0.1, 100, 1e-4, 0.5, 1000);
    FAIL() << "tau = 0.5 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tau"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)Units::from_tau(0.1, 100, 1e-4, 0.45, 1000), InputError);
  EXPECT_THROW((void)tau_from_nu(0.0, "fluid.nu"), InputError);
  try {
    (void)tau_from_nu(-0.01, "fluid.nu");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fluid.nu"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)Units(1e-3, 1e-5, 1000, -1e-6, "fluid.nu"), InputError);
  EXPECT_THROW((void)Units(0, 1e-5, 1000, 1e-6), InputError);
  EXPECT_DOUBLE_EQ(tau_from_nu(0.003), 0.509);
}

TEST(Units, PaperBaseCaseFromDimensionlessGroups) {
  // Derksen (2012) Table 1 and "Modeling Approach": L = 360, H = 300, D = 144, a = 6, nu = 0.003,
  // 3600 steps per revolution; physical example d = 1 mm, g = 9.8: D = 1.2 cm, L = 3 cm,
  // N = 49.5 rev/s, nu = 3.71e-6 m^2/s.
  const TankGroups g{};
  const TankLattice t = tank_lattice(g);
  EXPECT_DOUBLE_EQ(t.impeller_diameter, 144.0);
  EXPECT_NEAR(t.width, 360.0, 1e-12);                // 144/0.4 in floating point
  EXPECT_NEAR(t.height, 300.0, 1e-12);               // 5/6 of that
  EXPECT_NEAR(t.steps_per_revolution, 3600.0, 1e-9); // 144^2/(1920*0.003)
  EXPECT_NEAR(t.tau, 0.509, 1e-15);
  // g = N^2 D^2/(theta (rho_s/rho - 1) 2a) = (144/3600)^2/(24*1.5*12)
  EXPECT_NEAR(t.gravity, (144.0 / 3600.0) * (144.0 / 3600.0) / 432.0, 1e-18);
  // M from phi = 0.083 with Vi = 0.0018 L^3: 3559 (the paper's 3600 correspond to phi = 0.0839).
  EXPECT_EQ(t.n_spheres, 3559);
  // Re_p,tip = pi N D 2a/nu = pi Re (2a/D) = 160 pi (the paper quotes "400" for this group).
  EXPECT_NEAR(t.tip_speed * 2 * t.radius / t.nu, 160.0 * std::numbers::pi, 1e-9);
  const Units u = tank_units(t, 1.0e-3, 9.8, 1000.0);
  EXPECT_NEAR(u.length_si(t.impeller_diameter), 0.012, 1e-15);
  EXPECT_NEAR(u.length_si(t.width), 0.030, 1e-15);
  // The paper quotes N = 49.5 rev/s and nu = 3.71e-6 (3 significant digits): half a unit of the last digit.
  EXPECT_NEAR(u.to_si(Quantity::frequency, t.revolutions_per_step), 49.5, 0.05);
  EXPECT_NEAR(u.nu_si(), 3.71e-6, 0.005e-6);
  EXPECT_NEAR(u.nu_lattice(), 0.003, 1e-15);
  EXPECT_NEAR(u.acceleration_si(t.gravity), 9.8, 1e-12);
}

TEST(Units, TankGroupsGivenStepsOrBoth) {
  TankGroups g;
  g.nu_lattice.reset();
  g.steps_per_revolution = 3600;
  EXPECT_NEAR(tank_lattice(g).nu, 0.003, 1e-15);
  g.nu_lattice = 0.003; // both, consistent
  EXPECT_NO_THROW(tank_lattice(g));
  g.steps_per_revolution = 3000; // inconsistent with Re = 1920
  try {
    (void)tank_lattice(g);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("steps_per_revolution"), std::string::npos) << e.what();
  }
  g.nu_lattice = -0.001;
  g.steps_per_revolution.reset();
  EXPECT_THROW((void)tank_lattice(g), InputError);
  TankGroups h;
  h.density_ratio = 1.0;
  EXPECT_THROW((void)tank_lattice(h), InputError);
}

TEST(Units, TablePrintsSiAndLatticeValues) {
  const Units u = Units::from_tau(0.1, 100, 3.85e-4, 0.8, 970.0);
  const UnitsTable t = u.table(FlowScale{"d", 0.015, "u_inf", 0.038});
  std::ostringstream os;
  t.print(os);
  const std::string s = os.str();
  for (const char* name : {"dx", "dt", "tau", "d/dx", "Ma", "Re"})
    EXPECT_NE(s.find(name), std::string::npos) << name << "\n" << s;
  // Re = u d / nu = 0.038*0.015/3.85e-4 = 1.4805; d/dx = 15.
  bool found_re = false;
  for (const auto& r : t.rows()) {
    if (r.quantity.rfind("Re", 0) == 0) {
      EXPECT_NEAR(r.si, 0.038 * 0.015 / 3.85e-4, 1e-12);
      found_re = true;
    }
    if (r.quantity == "d (lattice: d/dx)") {
      EXPECT_NEAR(r.lattice, 15.0, 1e-12);
    }
  }
  EXPECT_TRUE(found_re);
  // The tank table lists N, M and theta too.
  const TankGroups g;
  const auto tank = tank_lattice(g);
  std::ostringstream os2;
  tank_table(g, tank, tank_units(tank, 1e-3, 9.8, 1000)).print(os2);
  EXPECT_NE(os2.str().find("theta"), std::string::npos);
  EXPECT_NE(os2.str().find("M (spheres)"), std::string::npos);
}

} // namespace
} // namespace lbmix::coupling
