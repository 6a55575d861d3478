// The in-place AA update must equal a plain two-array collide-then-stream (pull) update, cell by
// cell, for every mix of periodic faces, resting walls and moving walls.
#include "lbm/lattice.hpp"

#include <gtest/gtest.h>
#include <omp.h>
#include <vector>

using namespace lbmix::lbm;
using d3q19::Q;

namespace {

// Reference: f_new(x, i) = post-collision f(x - c_i, i), or half-way bounce-back
// f*(x, opp(i)) + 6 w_i c_i.u_w when x - c_i is behind a wall.
struct Reference {
  LatticeConfig cfg;
  std::vector<double> f; // [cell][i]
  std::vector<double> fx, fy, fz;
  std::size_t n() const { return std::size_t(cfg.size[0]) * cfg.size[1] * cfg.size[2]; }
  std::size_t idx(int x, int y, int z) const { return x + cfg.size[0] * (y + std::size_t(cfg.size[1]) * z); }

  // Independent BGK with Guo forcing (Guo, Zheng & Shi 2002): f* = f - (f - feq)/tau + (1 - 1/(2 tau)) S.
  void collide(std::vector<double>& post) const {
    const double tau = cfg.collision.tau;
    for (std::size_t c = 0; c < n(); ++c) {
      double rho = 0, j[3] = {0, 0, 0};
      for (int i = 0; i < Q; ++i) {
        rho += f[c * Q + i];
        for (int a = 0; a < 3; ++a)
          j[a] += d3q19::c[i][a] * f[c * Q + i];
      }
      const double F[3] = {fx[c], fy[c], fz[c]};
      double u[3];
      for (int a = 0; a < 3; ++a)
        u[a] = (j[a] + 0.5 * F[a]) / rho;
      const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
      for (int i = 0; i < Q; ++i) {
        double cu = 0, cF = 0, uF = 0;
        for (int a = 0; a < 3; ++a) {
          cu += d3q19::c[i][a] * u[a];
          cF += d3q19::c[i][a] * F[a];
          uF += u[a] * F[a];
        }
        const double feq = d3q19::w[i] * rho * (1 + 3 * cu + 4.5 * cu * cu - 1.5 * usq);
        const double S = d3q19::w[i] * (3 * (cF - uF) + 9 * cu * cF);
        post[c * Q + i] = f[c * Q + i] - (f[c * Q + i] - feq) / tau + (1 - 0.5 / tau) * S;
      }
    }
  }

  void step() {
    std::vector<double> post(f.size());
    collide(post);
    for (int z = 0; z < cfg.size[2]; ++z)
      for (int y = 0; y < cfg.size[1]; ++y)
        for (int x = 0; x < cfg.size[0]; ++x)
          for (int i = 0; i < Q; ++i) {
            int q[3] = {x - d3q19::c[i][0], y - d3q19::c[i][1], z - d3q19::c[i][2]};
            bool wall = false;
            std::array<double, 3> uw{};
            for (int a = 2; a >= 0; --a) {
              if (q[a] < 0 || q[a] >= cfg.size[a]) {
                if (cfg.boundaries.periodic(a))
                  q[a] = (q[a] + cfg.size[a]) % cfg.size[a];
                else if (!wall) {
                  wall = true;
                  uw = cfg.boundaries.faces[2 * a + (q[a] < 0 ? 0 : 1)].velocity;
                }
              }
            }
            const std::size_t c = idx(x, y, z);
            if (wall) {
              const double cu = d3q19::c[i][0] * uw[0] + d3q19::c[i][1] * uw[1] + d3q19::c[i][2] * uw[2];
              f[c * Q + i] = post[c * Q + d3q19::opposite[i]] + 6.0 * d3q19::w[i] * cu;
            } else {
              f[c * Q + i] = post[idx(q[0], q[1], q[2]) * Q + i];
            }
          }
  }
};

// `tolerance` bounds |lattice - reference| per population (O(0.05) values).
template <class Real = double>
void compare_with_reference(LatticeConfig cfg, int steps, double tolerance = 1e-14) {
  cfg.with_force = true;
  Lattice<Real> lat(cfg);
  Reference ref{cfg, {}, {}, {}, {}};
  ref.f.resize(ref.n() * Q);
  ref.fx.resize(ref.n());
  ref.fy.resize(ref.n());
  ref.fz.resize(ref.n());
  // A random-looking but deterministic initial state and force field.
  unsigned s = 12345;
  auto rnd = [&] {
    s = s * 1103515245u + 12345u;
    return double((s >> 8) & 0xffff) / 65536.0 - 0.5;
  };
  for (std::size_t c = 0; c < ref.n(); ++c) {
    // The reference starts from the values the lattice holds (in its precision).
    for (int a = 0; a < 3; ++a)
      lat.force(a)[c] = Real(1e-3 * rnd());
    ref.fx[c] = double(lat.force(0)[c]);
    ref.fy[c] = double(lat.force(1)[c]);
    ref.fz[c] = double(lat.force(2)[c]);
    Real g[Q];
    for (int i = 0; i < Q; ++i) {
      g[i] = Real(d3q19::w[i] * (1.0 + 0.1 * rnd()));
      ref.f[c * Q + i] = double(g[i]);
    }
    lat.set_populations(c, g);
  }
  for (int t = 0; t < steps; ++t) {
    lat.step();
    ref.step();
    for (std::size_t c = 0; c < ref.n(); ++c) {
      Real g[Q];
      lat.populations(c, g);
      for (int i = 0; i < Q; ++i)
        // Populations are O(0.05); a few steps of the same arithmetic in another order differ by
        // ~1e-17 per operation in double, so 1e-14 is round-off, far below any indexing or boundary
        // error (which moves a population by ~1e-3: the initial state's spread).
        ASSERT_NEAR(double(g[i]), ref.f[c * Q + i], tolerance)
            << "step " << t + 1 << " cell " << c << " direction " << i;
    }
  }
}

LatticeConfig small(std::array<int, 3> n) {
  LatticeConfig cfg;
  cfg.size = n;
  cfg.collision.tau = 0.7;
  cfg.collision.kind = CollisionKind::BGK;
  return cfg;
}

} // namespace

TEST(AaPattern, PeriodicBoxMatchesTwoArrayUpdate) {
  compare_with_reference(small({6, 5, 4}), 5);
}

TEST(AaPattern, WallsEverywhereMatchTwoArrayUpdate) {
  auto cfg = small({5, 4, 6});
  cfg.boundaries = Boundaries::all_walls();
  compare_with_reference(cfg, 5);
}

TEST(AaPattern, MovingWallsAndMixedFacesMatchTwoArrayUpdate) {
  auto cfg = small({7, 5, 4});
  cfg.boundaries.faces[YMinus].type = cfg.boundaries.faces[YPlus].type = FaceType::Wall;
  cfg.boundaries.faces[YPlus].velocity = {0.05, 0.0, 0.02};
  cfg.boundaries.faces[ZMinus].type = cfg.boundaries.faces[ZPlus].type = FaceType::Wall;
  cfg.boundaries.faces[ZMinus].velocity = {0.0, -0.03, 0.0};
  compare_with_reference(cfg, 6);
}

// Rows long enough for whole vectors of cells and a tail: at odd time 17 cells leave 7 tail cells
// and the 2 face cells, more than one vector of doubles holds (row_lanes.hpp), here with moving
// walls on the x faces (link terms on the face cells) and on z; 12 cells leave a tail of 2.
TEST(AaPattern, LongRowsWithTailsAndMovingXWallsMatchTwoArrayUpdate) {
  auto cfg = small({17, 4, 3});
  cfg.boundaries.faces[XMinus].type = cfg.boundaries.faces[XPlus].type = FaceType::Wall;
  cfg.boundaries.faces[XMinus].velocity = {0.0, 0.03, -0.02};
  cfg.boundaries.faces[XPlus].velocity = {0.0, -0.01, 0.04};
  cfg.boundaries.faces[ZMinus].type = cfg.boundaries.faces[ZPlus].type = FaceType::Wall;
  cfg.boundaries.faces[ZPlus].velocity = {0.02, 0.0, 0.0};
  compare_with_reference(cfg, 5);
  auto periodic = small({12, 3, 4});
  compare_with_reference(periodic, 4);
}

// Above the lattice's threshold for threads (32 768 cells), on two threads, with rows of 19 cells
// (no whole number of vectors in either precision): the local step takes each plane as one
// segment (a plane of 19 x 41 cells starts off a 64-byte boundary on most planes: the cells before
// the first boundary and the plane's tail packed), the neighbour step row by row. Float against
// the double reference: float round-off over 4 steps is ~1e-7 on populations of 0.05, 1e-6 is
// still a thousand times below an indexing error.
TEST(AaPattern, ThreadedPlanesWithRowsOffTheVectorMatchTwoArrayUpdate) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  auto cfg = small({19, 41, 43});
  cfg.boundaries.faces[YMinus].type = cfg.boundaries.faces[YPlus].type = FaceType::Wall;
  cfg.boundaries.faces[YPlus].velocity = {0.03, 0.0, -0.01};
  compare_with_reference<double>(cfg, 4);
  compare_with_reference<float>(cfg, 4, 1e-6);
  // Above the threshold with fewer planes than two a thread: the local step row by row in
  // parallel (the lattice's fallback).
  auto few_planes = small({19, 600, 3});
  compare_with_reference<double>(few_planes, 4);
  compare_with_reference<float>(few_planes, 4, 1e-6);
  omp_set_num_threads(saved);
}

TEST(AaPattern, NarrowBoxesOfOneAndTwoCells) {
  auto cfg = small({1, 6, 2});
  cfg.boundaries.faces[YMinus].type = cfg.boundaries.faces[YPlus].type = FaceType::Wall;
  compare_with_reference(cfg, 4);
  auto cfg2 = small({2, 1, 3});
  cfg2.boundaries.faces[XMinus].type = cfg2.boundaries.faces[XPlus].type = FaceType::Wall;
  cfg2.boundaries.faces[XPlus].velocity = {0.0, 0.04, 0.0};
  compare_with_reference(cfg2, 4);
}

// With every MRT rate equal to 1/tau the moment-space operator is BGK (d'Humieres 2002): this
// checks the moment basis, its inverse and the moment-space forcing against the plain BGK above.
TEST(AaPattern, MrtWithEqualRatesIsBgk) {
  auto cfg = small({6, 5, 4});
  cfg.collision.kind = CollisionKind::MRT;
  const double s = 1.0 / cfg.collision.tau;
  cfg.collision.mrt = {s, s, s, s, s};
  cfg.boundaries.faces[XMinus].type = cfg.boundaries.faces[XPlus].type = FaceType::Wall;
  cfg.boundaries.faces[XMinus].velocity = {0.0, 0.02, -0.01};
  compare_with_reference(cfg, 5);
}

// TRT with Lambda chosen so that omega_minus = omega_plus is BGK; Lambda = (tau - 1/2)^2.
TEST(AaPattern, TrtWithEqualRatesIsBgk) {
  auto cfg = small({4, 5, 3});
  cfg.collision.kind = CollisionKind::TRT;
  cfg.collision.magic = (cfg.collision.tau - 0.5) * (cfg.collision.tau - 0.5);
  cfg.boundaries.faces[ZMinus].type = cfg.boundaries.faces[ZPlus].type = FaceType::Wall;
  compare_with_reference(cfg, 4);
}
