// Backward-Euler lubrication (implicit_lubrication.hpp) and the near-contact resistance models
// (near_contact.hpp) against closed forms; the same bits on any number of threads.
#include "particles/implicit_lubrication.hpp"

#include "particles/lubrication.hpp"
#include "particles/resistance_functions.hpp"
#include "particles/velocity_update.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <omp.h>
#include <vector>

namespace lp = lbmix::particles;
using Eigen::Vector3d;

namespace {
constexpr double kPi = std::numbers::pi;
const lp::Box kBox = lp::Box::walls(Vector3d::Constant(-50.0), Vector3d::Constant(50.0));

lp::NearContactParams paper(double mu) {
  lp::NearContactParams p;
  p.model = lp::LubricationModel::Paper;
  p.viscosity = mu;
  return p;
}
// The exact model with its default constants at lattice viscosity nu (dx = dt = 1, rho = 1).
lp::NearContactParams exact(double nu) {
  lp::NearContactParams p;
  p.model = lp::LubricationModel::Exact;
  p.viscosity = nu;
  p.diffusion_length = std::sqrt(nu);
  return p;
}
double mass(const lp::SphereSet& s, std::size_t i) {
  return s.density[i] * lp::sphere_volume(s.radius[i]);
}
} // namespace

TEST(ImplicitLubrication, SphereAtAWallDecaysAsBackwardEuler) {
  // Radius 4, gap 0.1 above the floor z = -50, falling at 0.01: u_z' = u_z/(1 + c dt/m) with c of
  // Eq. 4 (s0 = 0.8, s1 = 8e-4); the recorded force c |u_z'| pushes it up. The sideways velocity
  // is untouched. The gap rebuilt from positions of size 50 carries ~1e-14 relative into c: 1e-12.
  const double mu = 1.0 / 6.0, a = 4.0, s = 0.1, dt = 1.0;
  lp::SphereSet set;
  set.add(Vector3d(0, 0, -50 + a + s), a, 1.16, 0, Vector3d(0.002, 0, -0.01));
  lp::ImplicitLubrication lub(paper(mu));
  std::vector<Vector3d> f(1, Vector3d::Zero());
  lub.apply(set, kBox, dt, f);
  const double c = 6 * kPi * mu * a * a * (1 / s - 1 / (0.2 * a));
  const double m = mass(set, 0);
  EXPECT_NEAR(set.velocity[0].z(), -0.01 / (1 + c * dt / m), 1e-12 * 0.01);
  EXPECT_EQ(set.velocity[0].x(), 0.002);
  EXPECT_NEAR(f[0].z(), c * 0.01 / (1 + c * dt / m), 1e-12 * c * 0.01);
  EXPECT_EQ(lub.stats().wall_contacts, 1u);
  EXPECT_NEAR(lub.stats().max_explicit_number, c * dt / m, 1e-12 * c * dt / m);
}

TEST(ImplicitLubrication, NeverReversesTheApproachForAnyCoefficient) {
  // c dt (1/m_i + 1/m_j) from 1e-4 to 1e8 (viscosity scanned): the relative normal velocity keeps its
  // sign and only shrinks (w'/w = 1/(1 + x) in (0, 1]); an explicit step, 1 - x, reverses it for x > 1
  // and amplifies it beyond 2 (the stability bound).
  for (double mu = 1e-6; mu < 1e6; mu *= 10) {
    lp::SphereSet set;
    set.add(Vector3d(0, 0, 0), 4.0, 1.16, 0, Vector3d(0.01, 0.003, 0));
    set.add(Vector3d(8.01, 0, 0), 4.0, 1.16, 0, Vector3d(-0.01, 0, 0.002));
    lp::ImplicitLubrication lub(paper(mu));
    std::vector<Vector3d> f(2, Vector3d::Zero());
    const double w = (set.velocity[1] - set.velocity[0]).x();
    lub.apply(set, kBox, 1.0, f);
    const double w_new = (set.velocity[1] - set.velocity[0]).x();
    const double x = lub.stats().max_explicit_number;
    EXPECT_LT(w_new, 0.0) << "mu = " << mu;
    EXPECT_GE(w_new, w);
    EXPECT_NEAR(w_new, w / (1 + x), 1e-14);
    // Explicit: w (1 - x).
    if (x > 2.0) {
      EXPECT_GT(std::abs(w * (1 - x)), std::abs(w)) << "explicit would grow at x = " << x;
    }
  }
}

TEST(ImplicitLubrication, PairConservesMomentumAndKeepsTangentialMotion) {
  // Unequal spheres (radii 3 and 5, densities 2 and 1.2), oblique approach, gap 0.05 along n = (1,1,0)/sqrt2.
  lp::SphereSet set;
  const Vector3d n = Vector3d(1, 1, 0).normalized();
  set.add(Vector3d::Zero(), 3.0, 2.0, 0, Vector3d(0.02, 0.01, -0.003));
  set.add(8.05 * n, 5.0, 1.2, 0, Vector3d(-0.01, 0.004, 0.002));
  const Vector3d p0 = mass(set, 0) * set.velocity[0] + mass(set, 1) * set.velocity[1];
  const Vector3d u0 = set.velocity[0], u1 = set.velocity[1];
  lp::ImplicitLubrication lub(paper(0.5));
  std::vector<Vector3d> f(2, Vector3d::Zero());
  lub.apply(set, kBox, 1.0, f);
  const Vector3d p1 = mass(set, 0) * set.velocity[0] + mass(set, 1) * set.velocity[1];
  EXPECT_LT((p1 - p0).norm(), 1e-15 * p0.norm() * 10); // round-off of two updates
  // Only the normal components change.
  auto tangential = [&](const Vector3d& v) { return v - v.dot(n) * n; };
  EXPECT_LT((tangential(set.velocity[0]) - tangential(u0)).norm(), 1e-17);
  EXPECT_LT((tangential(set.velocity[1]) - tangential(u1)).norm(), 1e-17);
  // w' = w/(1 + c dt (1/m_i + 1/m_j)), c of Eq. 4 with s0 = 0.2 * 3.
  const double s = 0.05, astar = 15.0 / 8.0;
  const double c = 6 * kPi * 0.5 * astar * astar * (1 / s - 1 / 0.6);
  const double x = c * (1 / mass(set, 0) + 1 / mass(set, 1));
  const double w = n.dot(u1 - u0), w_new = n.dot(set.velocity[1] - set.velocity[0]);
  EXPECT_NEAR(w_new, w / (1 + x), 1e-9 * std::abs(w)); // the gap from positions: ~1e-13 relative in c
  EXPECT_LT((f[0] + f[1]).norm(), 1e-18);              // action = reaction
  EXPECT_NEAR(f[0].dot(n), c * w_new, 1e-9 * std::abs(c * w_new));
}

TEST(ImplicitLubrication, ImmobilePartnersKeepTheirVelocityAndRecordTheReaction) {
  // A free sphere pushed onto a fixed one, and a driven pair: the immobile ones keep their velocity
  // (1/m = 0) and feel the reaction; with both immobile the force is c w (nothing changes).
  lp::SphereSet set;
  set.add(Vector3d(0, 0, 0), 4.0, 1.16, 0, Vector3d(0.01, 0, 0));                               // free
  set.add(Vector3d(8.02, 0, 0), 4.0, 1.16, 0, Vector3d::Zero(), Vector3d::Zero(), false);       // fixed
  set.add(Vector3d(0, 20, 0), 4.0, 1.0, 0, Vector3d(0.003, 0, 0), Vector3d::Zero(), false);     // driven
  set.add(Vector3d(8.04, 20, 0), 4.0, 1.0, 0, Vector3d(-0.003, 0, 0), Vector3d::Zero(), false); // driven
  lp::ImplicitLubrication lub(paper(1.0 / 6.0));
  std::vector<Vector3d> f(4, Vector3d::Zero());
  lub.apply(set, kBox, 1.0, f);
  EXPECT_EQ(set.velocity[1], Vector3d::Zero());
  EXPECT_GT(set.velocity[0].x(), 0.0); // slowed, not reversed
  EXPECT_LT(set.velocity[0].x(), 0.01);
  EXPECT_EQ(f[0], -f[1]);
  EXPECT_GT(f[1].x(), 0.0); // pushed away from the free sphere
  const double c = 6 * kPi / 6.0 * 4.0 * (1 / 0.04 - 1 / 0.8);
  EXPECT_EQ(set.velocity[2].x(), 0.003);
  EXPECT_NEAR(f[3].x(), c * 0.006, 1e-9 * c * 0.006);
  EXPECT_EQ(lub.stats().pair_contacts, 2u);
}

TEST(ImplicitLubrication, PairsOffOnlyWalls) {
  lp::SphereSet set;
  set.add(Vector3d(0, 0, 0), 4.0, 1.16, 0, Vector3d(0.01, 0, 0));
  set.add(Vector3d(8.02, 0, 0), 4.0, 1.16);
  lp::ImplicitLubrication lub(paper(1.0), /*pairs=*/false);
  std::vector<Vector3d> f(2, Vector3d::Zero());
  lub.apply(set, kBox, 1.0, f);
  EXPECT_EQ(set.velocity[0].x(), 0.01);
  EXPECT_EQ(f[0], Vector3d::Zero());
  std::vector<Vector3d> short_f(1);
  EXPECT_THROW(lub.apply(set, kBox, 1.0, short_f), std::invalid_argument);
}

TEST(NearContact, ExactModelAddsWhatTheGridMisses) {
  // c/(6 pi mu a*) + lambda(s_eff) = lambda(s): resolved + correction = exact, with
  // s_eff = sqrt(max(s - eps, 0)^2 + delta^2), delta = sqrt(abar)(d0 + d1 l), eps = sqrt(abar)(e0 + e1 l),
  // l = sqrt(nu) (dx = dt = 1), for s from the saturation gap to the range; zero beyond the range
  // (10 delta + 40 eps); saturated below s1. At tau = 1 and at the base case's nu = 0.003.
  const double a = 6.0;
  for (double nu : {1.0 / 6.0, 0.003}) {
    const lp::NearContactParams p = exact(nu);
    lp::NearContactResistance r(p);
    const double l = std::sqrt(nu);
    for (double a2 : {6.0, 7.0, 12.0, lp::kWall}) {
      const bool wall = std::isinf(a2);
      const double astar = wall ? a : a * a2 / (a + a2);
      const double abar = wall ? a : 2 * a * a2 / (a + a2);
      const double delta = std::sqrt(abar) * (p.delta0 + p.delta1 * l);
      const double eps =
          std::sqrt(abar) * (wall ? p.eps_wall0 + p.eps_wall1 * l : p.eps_pair0 + p.eps_pair1 * l);
      EXPECT_DOUBLE_EQ(r.delta(a, a2), delta);
      EXPECT_DOUBLE_EQ(r.eps(a, a2), eps);
      EXPECT_DOUBLE_EQ(r.range(a, a2), 10 * delta + 40 * eps);
      for (double s : {0.002, 0.01, 0.05, 0.3, 1.0, 3.0, 0.99 * r.range(a, a2)}) {
        const double open = std::max(s - eps, 0.0);
        const double total = r.coefficient(a, a2, s) / (6 * kPi * nu * astar) +
                             lp::squeeze_lambda(a, a2, std::sqrt(open * open + delta * delta));
        const double want = lp::squeeze_lambda(a, a2, s);
        // The tables interpolate to 1e-6 relative (in lambda, whose value near contact is ~ a*/s).
        EXPECT_NEAR(total, want, 2e-6 * want) << "nu = " << nu << ", a2 = " << a2 << ", s = " << s;
      }
      EXPECT_EQ(r.coefficient(a, a2, 1.01 * r.range(a, a2)), 0.0);
      const double sat = r.coefficient(a, a2, 6 * 2e-4);
      EXPECT_EQ(r.coefficient(a, a2, 1e-5), sat);
      EXPECT_EQ(r.coefficient(a, a2, -1e-3), sat); // round-off overlap
      EXPECT_GT(sat, 0.0);                         // the leak: the grid force saturates, the exact diverges
    }
    // The neighbour-search range covers every pair up to the largest radius.
    EXPECT_GE(r.max_range(12.0), r.range(12.0, 12.0));
    EXPECT_GE(r.max_range(12.0), r.range(12.0, lp::kWall));
  }
  // At nu = 0.003 two spheres a few spacings apart are over-resisted by the grid (eps > delta): the
  // correction is negative there, positive near contact.
  lp::NearContactResistance low(exact(0.003));
  EXPECT_LT(low.coefficient(6.0, 6.0, 1.0), 0.0);
  EXPECT_GT(low.coefficient(6.0, 6.0, 0.05), 0.0);
}

TEST(ImplicitLubrication, NegativeCoefficientIsLimited) {
  // A negative c (the grid over-resists) may at most double the relative normal velocity per step:
  // c dt (1/m_i + 1/m_j) is limited to -1/2. With the default constants at nu = 0.003 it is ~ -1e-3.
  lp::NearContactParams p = exact(0.003);
  p.viscosity = 1e4; // an unphysical viscosity, to reach the limit
  lp::SphereSet set;
  set.add(Vector3d(0, 0, 0), 6.0, 1.0, 0, Vector3d(0.001, 0, 0));
  set.add(Vector3d(13.0, 0, 0), 6.0, 1.0, 0, Vector3d(-0.001, 0, 0)); // gap 1.0
  lp::ImplicitLubrication lub(p);
  std::vector<Vector3d> f(2, Vector3d::Zero());
  lub.apply(set, kBox, 1.0, f);
  EXPECT_NEAR((set.velocity[1] - set.velocity[0]).x(), -0.004, 1e-15);
  lp::SphereSet base = set;
  base.velocity = {Vector3d(0.001, 0, 0), Vector3d(-0.001, 0, 0)};
  lp::ImplicitLubrication real(exact(0.003));
  real.apply(base, kBox, 1.0, f);
  EXPECT_LT(std::abs(real.stats().max_explicit_number), 1e-2);
}

TEST(NearContact, TablesFollowTheSeries) {
  // SqueezeTable vs the direct series over the table's range, and below 1e-4 a* (the near-contact
  // form with its constant matched): 1e-6 relative.
  for (double a2 : {1.0, 2.0, lp::kWall}) {
    const lp::SqueezeTable t(1.0, a2, 3.0);
    for (double s = 2e-5; s < 2.5 * t.reduced_radius(); s *= 1.37) {
      const double want = lp::squeeze_lambda(1.0, a2, s);
      EXPECT_NEAR(t.lambda(s), want, 1e-6 * want) << "a2 = " << a2 << ", s = " << s;
    }
  }
}

TEST(NearContact, PaperModelIsEquation4) {
  // The coefficient of the paper model is Eq. 4's scalar at unit n·Δu (lubrication_magnitude).
  lp::NearContactResistance r(paper(0.003));
  const double inf = lp::kWall;
  EXPECT_EQ(r.coefficient(6.0, inf, 0.3), lp::lubrication_magnitude(0.003, inf, 6.0, 0.3, 1.0, 1.2, 1.2e-3));
  EXPECT_EQ(r.coefficient(6.0, 7.0, 0.3), lp::lubrication_magnitude(0.003, 6.0, 7.0, 0.3, 1.0, 1.2, 1.2e-3));
  EXPECT_EQ(r.coefficient(6.0, 7.0, 1.21), 0.0);
  EXPECT_DOUBLE_EQ(r.range(6.0, 7.0), 1.2);
}

TEST(ImplicitLubrication, TheSameBitsOnAnyNumberOfThreads) {
  // The pairs' coefficients are computed in parallel (from 4096 listed pairs on), the sweep stays
  // serial: 1000 spheres of radii 3 and 2.5 at random in a box periodic in x and y with walls in z
  // (the exact model at nu = 0.003: more than 10 000 pairs in range), three sweeps on 1, 2 and 3
  // threads: the same velocities, forces and counts to the bit.
  const double L = 80.0;
  lp::Box box = lp::Box::walls(Vector3d::Zero(), Vector3d::Constant(L));
  box.periodic[0] = box.periodic[1] = true;
  std::uint64_t seed = 5;
  auto uniform = [&] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return double(seed >> 11) * 0x1.0p-53;
  };
  lp::SphereSet start;
  while (start.size() < 1000) {
    const double a = start.size() % 3 ? 3.0 : 2.5;
    const Vector3d x(L * uniform(), L * uniform(), a + (L - 2 * a) * uniform());
    bool free = true;
    for (std::size_t j = 0; j < start.size() && free; ++j) {
      Vector3d d = x - start.position[j];
      for (int k = 0; k < 2; ++k)
        d[k] -= L * std::round(d[k] / L);
      free = d.norm() > a + start.radius[j] + 0.01;
    }
    if (free)
      start.add(x, a, 2.5, 0, 0.02 * Vector3d(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5));
  }
  const int before = omp_get_max_threads();
  std::vector<lp::SphereSet> sets;
  std::vector<std::vector<Vector3d>> forces;
  std::vector<lp::ImplicitLubricationStats> stats;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    lp::ImplicitLubrication lub(exact(0.003));
    sets.push_back(start);
    forces.emplace_back(start.size(), Vector3d::Zero());
    for (int sweep = 0; sweep < 3; ++sweep)
      lub.apply(sets.back(), box, 1.0, forces.back());
    stats.push_back(lub.stats());
  }
  omp_set_num_threads(before);
  EXPECT_GT(stats[0].pair_contacts, 4096u);
  EXPECT_GT(stats[0].wall_contacts, 0u);
  for (std::size_t t = 1; t < sets.size(); ++t) {
    EXPECT_EQ(stats[t].pair_contacts, stats[0].pair_contacts);
    EXPECT_EQ(stats[t].wall_contacts, stats[0].wall_contacts);
    EXPECT_EQ(stats[t].max_explicit_number, stats[0].max_explicit_number);
    for (std::size_t i = 0; i < start.size(); ++i) {
      ASSERT_EQ(sets[t].velocity[i], sets[0].velocity[i]) << t + 1 << " threads, sphere " << i;
      ASSERT_EQ(forces[t][i], forces[0][i]) << t + 1 << " threads, sphere " << i;
    }
    EXPECT_NE(sets[t].velocity[0], start.velocity[0]);
  }
}
