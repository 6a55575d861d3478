// The tank's pitched-blade turbine (ibm/pitched_blade_turbine.hpp): sized volume, closed-form
// volume and area against sampling, the signed distance against an independent inside test and
// against the markers, normals, the down-pumping orientation, the marker layout, and lab-frame
// queries of the rotated body. Most tests use the tank of side L = 120 (D = 48, ~6 000 markers):
// the geometry scales with L, so its proportions are those of the base case L = 360.
#include "ibm/marker_spacing.hpp"
#include "ibm/pitched_blade_turbine.hpp"
#include "ibm/rigid_bodies.hpp"
#include "test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>

namespace lbmix::ibm {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double spacing = 0.7; // the paper's surface point spacing

Vec3 mat_vec(const Mat3& R, const Vec3& v) {
  return {R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
          R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
}
Vec3 mat_t_vec(const Mat3& R, const Vec3& v) {
  return {R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
          R[2] * v[0] + R[5] * v[1] + R[8] * v[2]};
}
double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double norm(const Vec3& a) {
  return std::sqrt(dot(a, a));
}
Vec3 axpy(double a, const Vec3& x, const Vec3& y) {
  return {a * x[0] + y[0], a * x[1] + y[1], a * x[2] + y[2]};
}

// Blade k's own frame, built from rotations rather than from the library's frame vectors: turn
// about z by the blade's azimuth θ_k, then about the radial axis by π - α, which takes the plate's
// width axis (local y) to -cos α e_θ + sin α e_z, so that the leading edge (in -e_θ, the direction
// of motion under Ω = -Ω e_z) is the upper one. Returns blade → body.
Mat3 blade_to_body(const PitchedBladeTurbine& g, int k) {
  const Mat3 A = rotation_about_axis({0.0, 0.0, 1.0}, 2.0 * pi * k / g.blade_count);
  const Mat3 B = rotation_about_axis({1.0, 0.0, 0.0}, pi - g.pitch);
  Mat3 AB{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int l = 0; l < 3; ++l)
        AB[3 * i + j] += A[3 * i + l] * B[3 * l + j];
  return AB;
}

// The reference inside test, parts 0 .. n-1 blades, n hub, n + 1 shaft.
class Reference {
public:
  explicit Reference(const PitchedBladeTurbine& g) : g_(g) {
    for (int k = 0; k < g.blade_count; ++k)
      frames_.push_back(blade_to_body(g, k));
  }
  bool inside_part(const Vec3& x, int part) const {
    const int n = g_.blade_count;
    const double rho2 = x[0] * x[0] + x[1] * x[1];
    if (part == n)
      return rho2 < 0.25 * g_.hub_diameter * g_.hub_diameter && std::fabs(x[2]) < 0.5 * g_.hub_height;
    if (part == n + 1)
      return rho2 < 0.25 * g_.shaft_diameter * g_.shaft_diameter && x[2] > 0.0 && x[2] < g_.shaft_top;
    const Vec3 q = mat_t_vec(frames_[part], x);
    return q[0] > 0.0 && q[0] < 0.5 * g_.diameter && std::fabs(q[1]) < 0.5 * g_.blade_width &&
           std::fabs(q[2]) < 0.5 * g_.blade_thickness;
  }
  // Inside any part but `skip`.
  bool inside(const Vec3& x, int skip = -1) const {
    for (int p = 0; p < g_.blade_count + 2; ++p)
      if (p != skip && inside_part(x, p))
        return true;
    return false;
  }
  const Mat3& frame(int k) const { return frames_[k]; }

private:
  PitchedBladeTurbine g_;
  std::vector<Mat3> frames_;
};

// A geometry unlike the standard one (six blades at 0.6 rad, wider and thicker, larger hub), to
// exercise the closed forms with other proportions.
PitchedBladeTurbine other_turbine() {
  PitchedBladeTurbine g;
  g.diameter = 40.0;
  g.blade_count = 6;
  g.pitch = 0.6;
  g.blade_width = 10.0;
  g.blade_thickness = 1.6;
  g.hub_diameter = 12.0;
  g.hub_height = 11.0;
  g.shaft_diameter = 5.0;
  g.shaft_top = 30.0;
  return g;
}

TEST(PitchedBladeTurbine, DerksenBaseCaseVolumeAndDimensions) {
  const double L = 360.0;
  const PitchedBladeTurbine g = derksen2012_turbine(L);
  const double V = pitched_blade_turbine_volume(g);
  std::printf(
      "L = 360: D %.4g, W %.4g, t %.4g, hub %.4g x %.4g, shaft %.4g (%.4f D) to z = %.4g, V_i/L^3 %.6f\n",
      g.diameter, g.blade_width, g.blade_thickness, g.hub_diameter, g.hub_height, g.shaft_diameter,
      g.shaft_diameter / g.diameter, g.shaft_top, V / (L * L * L));
  // The requirement: within 5 % of the paper's V_i = 0.0018 L³. The shaft is solved for it
  // in closed form, so it holds to round-off.
  EXPECT_NEAR(V, 0.0018 * L * L * L, 0.05 * 0.0018 * L * L * L);
  EXPECT_NEAR(V, 0.0018 * L * L * L, 1e-12 * L * L * L);
  EXPECT_DOUBLE_EQ(g.diameter, 144.0);
  EXPECT_EQ(g.blade_count, 4);
  EXPECT_DOUBLE_EQ(g.pitch, pi / 4.0);
  EXPECT_NEAR(g.blade_thickness, 0.021 * 144.0, 1e-12);
  EXPECT_NEAR(g.blade_width, 144.0 / 5.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.shaft_top, 150.0); // H/2 = 5L/12 above the centre
  EXPECT_GT(g.shaft_diameter, 0.1 * g.diameter);
  EXPECT_LT(g.shaft_diameter, g.hub_diameter);
  // Scale invariance: the reduced tanks have the same V_i/L³.
  for (double l : {120.0, 180.0, 240.0})
    EXPECT_NEAR(pitched_blade_turbine_volume(derksen2012_turbine(l)) / (l * l * l), 0.0018, 1e-15);
}

// Stratified sampling (one random point per cell of a regular grid) of the rotor's bounding box
// and of the shaft's above the hub, which together hold the body; counts SDF < 0 and checks the
// sign against the independent inside test at every sample.
void check_volume_by_sampling(const PitchedBladeTurbine& g, double cell) {
  const PitchedBladeTurbineShape shape(g);
  const Reference ref(g);
  test::Random rng(2012);
  const double R = std::max(g.tip_radius(), 0.5 * g.hub_diameter), hz = 0.5 * g.hub_height;
  const double Rs = 0.5 * g.shaft_diameter;
  double volume = 0.0;
  long disagree = 0, samples = 0;
  auto sample_box = [&](Vec3 lo, Vec3 hi) {
    std::array<int, 3> n;
    Vec3 h;
    for (int d = 0; d < 3; ++d) {
      n[d] = std::max(1, static_cast<int>(std::ceil((hi[d] - lo[d]) / cell)));
      h[d] = (hi[d] - lo[d]) / n[d];
    }
    long inside = 0;
    for (int k = 0; k < n[2]; ++k)
      for (int j = 0; j < n[1]; ++j)
        for (int i = 0; i < n[0]; ++i) {
          const Vec3 x{lo[0] + (i + rng.uniform()) * h[0], lo[1] + (j + rng.uniform()) * h[1],
                       lo[2] + (k + rng.uniform()) * h[2]};
          const bool in = shape.signed_distance(x) < 0.0;
          inside += in;
          disagree += in != ref.inside(x);
          ++samples;
        }
    volume += inside * h[0] * h[1] * h[2];
  };
  sample_box({-R, -R, -hz}, {R, R, hz});
  sample_box({-Rs, -Rs, hz}, {Rs, Rs, g.shaft_top});
  const double exact = pitched_blade_turbine_volume(g);
  std::printf("volume: closed form %.6g, sampled %.6g (%ld samples, rel. diff %.2e)\n", exact, volume,
              samples, volume / exact - 1.0);
  // The stratified estimate's error comes from the cells cut by the surface, about
  // √(area/cell²)·cell³/2 = 0.15 % here; 0.5 % is over three of those.
  EXPECT_NEAR(volume, exact, 5e-3 * exact);
  EXPECT_EQ(disagree, 0) << "SDF sign differs from the inside test";
}

TEST(PitchedBladeTurbine, ClosedFormVolumeMatchesSampling) {
  check_volume_by_sampling(derksen2012_turbine(120.0), 0.4);
  check_volume_by_sampling(other_turbine(), 0.4);
}

// Exposed area by sampling every part's full surface and keeping the points outside all other
// parts (independent inside test), against the closed form per surface.
void check_area_by_sampling(const PitchedBladeTurbine& g) {
  const ImpellerArea exact = pitched_blade_turbine_area(g);
  const Reference ref(g);
  const int n = g.blade_count, grid = 200;
  test::Random rng(7);
  // Area of {point(a, b) : (a, b) ∈ [0,1)²} with `full` its whole area, exposed part by sampling.
  auto exposed = [&](int part, double full, const std::function<Vec3(double, double)>& point) {
    long kept = 0;
    for (int i = 0; i < grid; ++i)
      for (int j = 0; j < grid; ++j)
        kept += !ref.inside(point((i + rng.uniform()) / grid, (j + rng.uniform()) / grid), part);
    return full * kept / (static_cast<double>(grid) * grid);
  };
  const double W = g.blade_width, t = g.blade_thickness, len = 0.5 * g.diameter;
  const double Rh = 0.5 * g.hub_diameter, hz = 0.5 * g.hub_height, Rs = 0.5 * g.shaft_diameter;
  double faces = 0.0, edges = 0.0, tips = 0.0;
  for (int k = 0; k < n; ++k) {
    const Mat3& B = ref.frame(k);
    auto on = [&](double q0, double q1, double q2) { return mat_vec(B, {q0, q1, q2}); };
    for (double m : {-0.5 * t, 0.5 * t})
      faces += exposed(k, len * W, [&](double a, double b) { return on(a * len, (b - 0.5) * W, m); });
    for (double s : {-0.5 * W, 0.5 * W})
      edges += exposed(k, len * t, [&](double a, double b) { return on(a * len, s, (b - 0.5) * t); });
    tips += exposed(k, W * t, [&](double a, double b) { return on(len, (a - 0.5) * W, (b - 0.5) * t); });
  }
  auto ring = [](double r, double phi, double z) { return Vec3{r * std::cos(phi), r * std::sin(phi), z}; };
  const double side = exposed(n, 2 * pi * Rh * g.hub_height,
                              [&](double a, double b) { return ring(Rh, 2 * pi * a, (2 * b - 1) * hz); });
  // Discs sampled uniformly in area: r = R √a.
  const double bottom =
      exposed(n, pi * Rh * Rh, [&](double a, double b) { return ring(Rh * std::sqrt(a), 2 * pi * b, -hz); });
  const double top =
      exposed(n, pi * Rh * Rh, [&](double a, double b) { return ring(Rh * std::sqrt(a), 2 * pi * b, hz); });
  const double shaft = exposed(n + 1, 2 * pi * Rs * g.shaft_top,
                               [&](double a, double b) { return ring(Rs, 2 * pi * a, b * g.shaft_top); });
  const std::array<std::pair<double, double>, 7> pairs = {{{faces, exact.blade_faces},
                                                           {edges, exact.blade_edges},
                                                           {tips, exact.blade_tips},
                                                           {side, exact.hub_side},
                                                           {bottom, exact.hub_bottom},
                                                           {top, exact.hub_top},
                                                           {shaft, exact.shaft_side}}};
  const char* names[] = {"blade faces", "blade edges", "blade tips", "hub side",
                         "hub bottom",  "hub top",     "shaft side"};
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    // 40 000 stratified samples per face: the cut-out boundaries leave an error of order 1e-3 of
    // the face; 1 % of each surface catches a wrong cut-out (a missing footprint is 10-15 %).
    EXPECT_NEAR(pairs[i].first, pairs[i].second, 0.01 * pairs[i].second) << names[i];
  }
}

TEST(PitchedBladeTurbine, ClosedFormAreaMatchesSampling) {
  check_area_by_sampling(derksen2012_turbine(120.0));
  check_area_by_sampling(other_turbine());
}

// Points scattered around the surface: each marker displaced by a random vector of length ≤ 3.
std::vector<Vec3> points_near_surface(const ImpellerMarkers& m, std::size_t every, double reach) {
  test::Random rng(99);
  std::vector<Vec3> x;
  for (std::size_t l = 0; l < m.size(); l += every)
    x.push_back({m.markers.position[0][l] + rng.uniform(-reach, reach),
                 m.markers.position[1][l] + rng.uniform(-reach, reach),
                 m.markers.position[2][l] + rng.uniform(-reach, reach)});
  return x;
}

TEST(PitchedBladeTurbine, SignMatchesInsideTestNearTheSurface) {
  for (const PitchedBladeTurbine& g : {derksen2012_turbine(120.0), other_turbine()}) {
    const PitchedBladeTurbineShape shape(g);
    const Reference ref(g);
    const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
    long disagree = 0, inside = 0;
    const std::vector<Vec3> pts = points_near_surface(m, 1, 1.5);
    for (const Vec3& x : pts) {
      const double d = shape.signed_distance(x);
      inside += d < 0.0;
      disagree += (d < 0.0) != ref.inside(x);
    }
    EXPECT_EQ(disagree, 0);
    EXPECT_GT(inside, static_cast<long>(pts.size() / 10)); // both signs were exercised
  }
}

TEST(PitchedBladeTurbine, NormalsAreUnitAndOutward) {
  const PitchedBladeTurbine g = derksen2012_turbine(120.0);
  const PitchedBladeTurbineShape shape(g);
  const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
  const double eps = 1e-3;
  long outside = 0, inside = 0;
  for (const Vec3& x : points_near_surface(m, 3, 3.0)) {
    const ImpellerSurfacePoint p = shape.closest(x);
    ASSERT_NEAR(norm(p.normal), 1.0, 1e-12);
    const double ahead = shape.signed_distance(axpy(eps, p.normal, x));
    if (p.distance > 0.0) {
      ++outside;
      // Outside, the distance grows at unit rate along the normal (the nearest surface point stays
      // the same), and stepping back by the distance lands on the surface.
      EXPECT_NEAR(ahead - p.distance, eps, 1e-9);
      EXPECT_NEAR(shape.signed_distance(axpy(-p.distance, p.normal, x)), 0.0, 1e-9);
    } else {
      ++inside;
      // Inside, the deepest part's distance grows at unit rate along its face normal; another part
      // may take over the minimum, so only growth is certain.
      EXPECT_GT(ahead, p.distance);
    }
  }
  EXPECT_GT(outside, 100);
  EXPECT_GT(inside, 100);
}

TEST(PitchedBladeTurbine, DistanceAgreesWithNearestMarker) {
  // Markers lie on the exposed surface, so no outside point is nearer the surface than to its
  // nearest marker, and they cover it, so the nearest marker is at most about a spacing farther.
  const PitchedBladeTurbine g = derksen2012_turbine(120.0);
  const PitchedBladeTurbineShape shape(g);
  const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
  const MarkerTemplate& t = m.markers;
  double worst = 0.0;
  for (const Vec3& x : points_near_surface(m, 17, 3.0)) {
    const double d = shape.signed_distance(x);
    if (d <= 0.0)
      continue;
    double best = 1e300;
    for (std::size_t l = 0; l < t.size(); ++l)
      best = std::min(best,
                      std::hypot(x[0] - t.position[0][l], x[1] - t.position[1][l], x[2] - t.position[2][l]));
    EXPECT_GE(best, d - 1e-9);
    worst = std::max(worst, best - d);
  }
  std::printf("nearest marker at most %.3f farther than the surface\n", worst);
  EXPECT_LE(worst, spacing);
}

TEST(PitchedBladeTurbine, NearIsAConservativeRejection) {
  const PitchedBladeTurbine g = derksen2012_turbine(120.0);
  const PitchedBladeTurbineShape shape(g);
  test::Random rng(5);
  const double margin = 6.0; // a sphere radius
  long rejected = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 x{rng.uniform(-40, 40), rng.uniform(-40, 40), rng.uniform(-30, 60)};
    if (!shape.near(x, margin)) {
      ++rejected;
      EXPECT_GT(shape.signed_distance(x), margin);
    }
  }
  EXPECT_GT(rejected, 10000); // it does reject most of the box
}

TEST(PitchedBladeTurbine, PressureFaceLeadsAndFacesDown) {
  // Ω = -e_z (clockwise seen from the top): a body point x moves with v = Ω × x = (y, -x, 0). The
  // face whose outward normal points along v advances into the fluid and pushes it along that
  // normal; for a down-pumping impeller that normal must point down.
  const PitchedBladeTurbine g = derksen2012_turbine(120.0);
  const PitchedBladeTurbineShape shape(g);
  const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
  double thrust = 0.0; // Σ A (n·v)₊ n_z over blade markers: the advancing faces' push
  for (std::size_t l = 0; l < m.size(); ++l) {
    if (m.blade[l] < 0)
      continue;
    const Vec3 x{m.markers.position[0][l], m.markers.position[1][l], m.markers.position[2][l]};
    const Vec3 v{x[1], -x[0], 0.0};
    const ImpellerSurfacePoint p = shape.closest(x);
    ASSERT_EQ(p.part, ImpellerPart::blade);
    ASSERT_EQ(p.blade, m.blade[l]);
    const double nv = dot(p.normal, v);
    switch (m.surface[l]) {
    case ImpellerSurface::blade_pressure_face:
      EXPECT_GT(nv, 0.0);
      EXPECT_LT(p.normal[2], 0.0);
      break;
    case ImpellerSurface::blade_suction_face:
      EXPECT_LT(nv, 0.0);
      EXPECT_GT(p.normal[2], 0.0);
      break;
    case ImpellerSurface::blade_leading_edge: // the upper edge leads
      EXPECT_GT(nv, 0.0);
      EXPECT_GT(x[2], 0.0);
      break;
    case ImpellerSurface::blade_trailing_edge:
      EXPECT_LT(nv, 0.0);
      EXPECT_LT(x[2], 0.0);
      break;
    default:
      break;
    }
    thrust += m.markers.area[l] * std::max(0.0, nv) * p.normal[2];
  }
  EXPECT_LT(thrust, 0.0);
}

TEST(PitchedBladeTurbineMarkers, LieOnTheSurfaceAndNotInsideAnotherPart) {
  for (const PitchedBladeTurbine& g : {derksen2012_turbine(120.0), other_turbine()}) {
    const PitchedBladeTurbineShape shape(g);
    const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
    ASSERT_EQ(m.surface.size(), m.size());
    ASSERT_EQ(m.blade.size(), m.size());
    double worst = 0.0;
    for (std::size_t l = 0; l < m.size(); ++l) {
      const Vec3 x{m.markers.position[0][l], m.markers.position[1][l], m.markers.position[2][l]};
      // The union's SDF is negative at a point inside any part, so |SDF| ≈ 0 also says that the
      // marker is not inside another part.
      worst = std::max(worst, std::fabs(shape.signed_distance(x)));
      EXPECT_GT(m.markers.area[l], 0.0);
      EXPECT_LT(x[2], g.shaft_top); // no markers on the lid
    }
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(PitchedBladeTurbineMarkers, AreaSumsToExposedArea) {
  for (double L : {120.0, 360.0}) {
    const PitchedBladeTurbine g = derksen2012_turbine(L);
    const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
    const ImpellerArea a = pitched_blade_turbine_area(g);
    std::array<double, 9> sum{};
    for (std::size_t l = 0; l < m.size(); ++l)
      sum[static_cast<int>(m.surface[l])] += m.markers.area[l];
    using S = ImpellerSurface;
    auto s = [&](S x) { return sum[static_cast<int>(x)]; };
    // The weights integrate each face by the midpoint rule over its rows; the rows' cut-out ends
    // (at the hub) are exact, so only the curvature of the cut across rows and the footprints'
    // corners on the hub side leave an error, below 0.1 % of each surface (measured 0.06 % at most).
    const double tol = 2e-3;
    EXPECT_NEAR(s(S::blade_pressure_face) + s(S::blade_suction_face), a.blade_faces, tol * a.blade_faces);
    EXPECT_NEAR(s(S::blade_leading_edge) + s(S::blade_trailing_edge), a.blade_edges, tol * a.blade_edges);
    EXPECT_NEAR(s(S::blade_tip), a.blade_tips, 1e-12 * a.blade_tips);
    EXPECT_NEAR(s(S::hub_side), a.hub_side, tol * a.hub_side);
    EXPECT_NEAR(s(S::hub_bottom), a.hub_bottom, 1e-12 * a.hub_bottom);
    EXPECT_NEAR(s(S::hub_top), a.hub_top, 1e-12 * a.hub_top);
    EXPECT_NEAR(s(S::shaft_side), a.shaft_side, 1e-12 * a.shaft_side);
    double total = 0.0;
    for (double x : sum)
      total += x;
    std::printf("L = %g: %zu markers, area %.6g (closed form %.6g, rel. diff %.1e)\n", L, m.size(), total,
                a.total(), total / a.total() - 1.0);
    EXPECT_NEAR(total, a.total(), 5e-4 * a.total());
  }
}

TEST(PitchedBladeTurbineMarkers, SpacingStatistics) {
  const PitchedBladeTurbine g = derksen2012_turbine(120.0);
  const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);
  const std::vector<double> nn = nearest_neighbour_distances(m.markers);
  const SpacingStats s = spacing_stats(nn);
  // The cell list finds exactly the distances of the O(N²) search.
  const SpacingStats ref = nearest_neighbour_stats(m.markers);
  EXPECT_EQ(s.min, ref.min);
  EXPECT_EQ(s.max, ref.max);
  EXPECT_NEAR(s.mean, ref.mean, 1e-12);
  const auto close = std::count_if(nn.begin(), nn.end(), [](double d) { return d < 0.6 * spacing; });
  std::printf("L = 120: %zu markers, nearest neighbour min %.4f mean %.4f max %.4f; %ld below 0.6 s\n",
              m.size(), s.min, s.mean, s.max, static_cast<long>(close));
  // No hole wider than the spacing (steps are length / round(length / s) ≤ 1.5 s only for faces
  // shorter than 1.5 s; none is); the closest pairs sit across edges (half a step from each face:
  // 0.71 s at a right angle) and at the blade-hub junction, where a blade face meets the hub side
  // at 45°: no pair closer than 0.4 s, and such pairs stay a few percent of all markers.
  EXPECT_LE(s.max, 1.05 * spacing);
  EXPECT_GE(s.min, 0.4 * spacing);
  EXPECT_GT(s.mean, 0.9 * spacing);
  EXPECT_LE(s.mean, spacing);
  EXPECT_LT(close, static_cast<long>(m.size() / 20));
}

TEST(PitchedBladeTurbine, RotatedBodyGivesConsistentLabQueries) {
  // The impeller at angle -Ω t about z (Ω = -Ω e_z, clockwise from the top), posed as a rigid body.
  const PitchedBladeTurbine g = derksen2012_turbine(120.0);
  const PitchedBladeTurbineShape shape(g);
  const ImpellerMarkers im = pitched_blade_turbine_markers(g, spacing);
  const double omega = 2.0 * pi / 3600.0, time = 211.0; // the paper's 3600 steps per revolution
  const Vec3 c{60.3, 59.8, 50.4};
  const Mat3 R = rotation_about_axis({0.0, 0.0, 1.0}, -omega * time);
  RigidBodies bodies;
  bodies.add_body(bodies.add_template(im.markers), c, {0.0, 0.0, 0.0}, {0.0, 0.0, -omega}, R);
  MarkerSet ms;
  pose_markers(bodies, ms);
  for (std::size_t l = 0; l < ms.size(); ++l) {
    const Vec3 X{ms.position[0][l], ms.position[1][l], ms.position[2][l]};
    const ImpellerSurfacePoint p = shape.closest_lab(X, c, R);
    ASSERT_NEAR(p.distance, 0.0, 1e-9);
    if (im.surface[l] == ImpellerSurface::blade_pressure_face) {
      // In the lab the pressure face still moves along its outward normal and that normal points down.
      const Vec3 U{ms.u_target[0][l], ms.u_target[1][l], ms.u_target[2][l]};
      EXPECT_GT(dot(U, p.normal), 0.0);
      EXPECT_LT(p.normal[2], 0.0);
    }
  }
  // Lab queries: the n-fold symmetry (a quarter turn more gives the same body), the normal is the
  // gradient of the lab-frame distance, and near_lab never rejects a point within the margin.
  const Mat3 Rq = rotation_about_axis({0.0, 0.0, 1.0}, -omega * time + 2.0 * pi / g.blade_count);
  const double h = 1e-5;
  long checked = 0;
  for (const Vec3& xb : points_near_surface(im, 7, 3.0)) {
    const Vec3 x = axpy(1.0, mat_vec(R, xb), c);
    const ImpellerSurfacePoint p = shape.closest_lab(x, c, R);
    const ImpellerSurfacePoint q = shape.closest_lab(x, c, Rq);
    EXPECT_NEAR(p.distance, q.distance, 1e-9);
    for (int d = 0; d < 3; ++d)
      EXPECT_NEAR(p.normal[d], q.normal[d], 1e-9);
    // (plus round-off: the hub's bottom face lies on the rotor's bounding cylinder)
    EXPECT_TRUE(shape.near_lab(x, c, R, std::max(0.0, p.distance) + 1e-9));
    if (p.distance < 0.2)
      continue; // the gradient is that of a smooth function only away from the surface
    for (int d = 0; d < 3; ++d) {
      Vec3 xp = x, xm = x;
      xp[d] += h;
      xm[d] -= h;
      const double grad =
          (shape.closest_lab(xp, c, R).distance - shape.closest_lab(xm, c, R).distance) / (2 * h);
      EXPECT_NEAR(grad, p.normal[d], 1e-6);
    }
    // and the body-frame query of the transformed point is the same one
    EXPECT_NEAR(shape.signed_distance(xb), p.distance, 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(PitchedBladeTurbine, RejectsInvalidGeometry) {
  PitchedBladeTurbine g = derksen2012_turbine(120.0);
  EXPECT_NO_THROW(g.validate());
  auto bad = [&](auto change) {
    PitchedBladeTurbine b = g;
    change(b);
    EXPECT_THROW(b.validate(), std::invalid_argument);
    EXPECT_THROW(PitchedBladeTurbineShape{b}, std::invalid_argument);
  };
  bad([](PitchedBladeTurbine& b) { b.shaft_diameter = b.hub_diameter; });
  bad([](PitchedBladeTurbine& b) { b.pitch = 0.0; });
  bad([](PitchedBladeTurbine& b) { b.hub_height = b.blade_projected_height(); });
  bad([](PitchedBladeTurbine& b) { b.hub_diameter = 0.5 * b.blade_width; });
  bad([](PitchedBladeTurbine& b) { b.shaft_top = 0.0; });
  bad([](PitchedBladeTurbine& b) { b.blade_count = 1; });
  // A volume beyond what a shaft narrower than the hub can hold, or below blades plus hub.
  EXPECT_THROW(with_shaft_for_volume(g, 1e6), std::invalid_argument);
  EXPECT_THROW(with_shaft_for_volume(g, 1.0), std::invalid_argument);
  EXPECT_THROW(pitched_blade_turbine_markers(g, 0.0), std::invalid_argument);
}

} // namespace
} // namespace lbmix::ibm
