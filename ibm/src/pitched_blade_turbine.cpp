#include "ibm/pitched_blade_turbine.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace lbmix::ibm {
namespace {

constexpr double pi = std::numbers::pi;
// Golden angle: successive rings of a disc start at azimuths this far apart, so that the rings'
// first markers do not line up along one radius.
const double golden_angle = pi * (3.0 - std::sqrt(5.0));

double dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
double clip0(double x) {
  return x > 0.0 ? x : 0.0;
}
int steps(double length, double spacing) {
  return std::max(1, static_cast<int>(std::lround(length / spacing)));
}

// Antiderivatives on |u| ≤ R (the caller keeps u inside): ∫√(R²-u²) du, ∫u√(R²-u²) du,
// ∫R/√(R²-u²) du, ∫Ru/√(R²-u²) du.
double int_root(double R, double u) {
  return 0.5 * (u * std::sqrt(clip0(R * R - u * u)) + R * R * std::asin(std::clamp(u / R, -1.0, 1.0)));
}
double int_u_root(double R, double u) {
  const double q = clip0(R * R - u * u);
  return -q * std::sqrt(q) / 3.0;
}
double int_inv_root(double R, double u) {
  return R * std::asin(std::clamp(u / R, -1.0, 1.0));
}
double int_u_inv_root(double R, double u) {
  return -R * std::sqrt(clip0(R * R - u * u));
}

// The blade cross-section (the W × t rectangle tilted by α) seen along e_r: u = -s cos α + m sin α
// is uniform over a sum of two uniform variables of widths a = W cos α and b = t sin α, so its
// vertical chord g(u) is the trapezoid W t × (the density of that sum): plateau W t / max(a, b) on
// |u| ≤ |a - b|/2, linear ramps to zero at |u| = (a + b)/2. Returns ∫ g(u) f(u) du with f given by
// its antiderivatives F (∫f) and Fu (∫u f): on each linear piece g = c0 + c1 u.
template <class F, class Fu>
double chord_integral(const PitchedBladeTurbine& g, F&& f, Fu&& fu) {
  const double a = g.blade_width * std::cos(g.pitch), b = g.blade_thickness * std::sin(g.pitch);
  const double plateau = g.blade_width * g.blade_thickness / std::max(a, b);
  const double u1 = 0.5 * std::fabs(a - b), u2 = 0.5 * (a + b), slope = plateau / std::min(a, b);
  auto piece = [&](double lo, double hi, double c0, double c1) {
    return c0 * (f(hi) - f(lo)) + c1 * (fu(hi) - fu(lo));
  };
  // Ramp up on [-u2, -u1]: g = slope (u + u2); plateau; ramp down on [u1, u2]: g = slope (u2 - u).
  return piece(-u2, -u1, slope * u2, slope) + piece(-u1, u1, plateau, 0.0) +
         piece(u1, u2, slope * u2, -slope);
}

// Area of the part of a blade face inside the hub: the face is a family of lines along e_r at
// offsets u in [u_lo, u_hi] (u linear in the face's other coordinate with |du/dσ| = rate), each
// inside the hub for 0 ≤ ρ < √(R_h² - u²).
double face_inside_hub(double R, double u_lo, double u_hi, double rate) {
  return (int_root(R, u_hi) - int_root(R, u_lo)) / rate;
}

// Signed distance and outward normal of an axis-aligned box in its own coordinates l (centre at
// the origin, half extents h): the standard box distance (exact outside and inside).
void box_distance(const double l[3], const double h[3], double& d, double n[3]) {
  double q[3], out2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    q[i] = std::fabs(l[i]) - h[i];
    if (q[i] > 0.0)
      out2 += q[i] * q[i];
  }
  if (out2 > 0.0) {
    d = std::sqrt(out2);
    for (int i = 0; i < 3; ++i)
      n[i] = q[i] > 0.0 ? std::copysign(q[i] / d, l[i]) : 0.0;
    return;
  }
  int k = 0;
  if (q[1] > q[k])
    k = 1;
  if (q[2] > q[k])
    k = 2;
  d = q[k];
  n[0] = n[1] = n[2] = 0.0;
  n[k] = l[k] >= 0.0 ? 1.0 : -1.0;
}

// The same for a vertical cylinder of radius R about the z axis with |z - zc| ≤ hz: a 2-D box in
// (ρ, z). Writes the normal as a body-frame vector.
void cylinder_distance(const Vec3& x, double R, double zc, double hz, double& d, Vec3& n) {
  const double rho = std::hypot(x[0], x[1]);
  // Radial unit vector; on the axis any horizontal direction will do.
  const double ex = rho > 0.0 ? x[0] / rho : 1.0, ey = rho > 0.0 ? x[1] / rho : 0.0;
  const double lz = x[2] - zc;
  const double qr = rho - R, qz = std::fabs(lz) - hz;
  if (qr > 0.0 || qz > 0.0) {
    const double orr = clip0(qr), oz = clip0(qz);
    d = std::hypot(orr, oz);
    const double nr = orr / d, nz = std::copysign(oz / d, lz);
    n = {nr * ex, nr * ey, nz};
    return;
  }
  if (qr > qz) {
    d = qr;
    n = {ex, ey, 0.0};
  } else {
    d = qz;
    n = {0.0, 0.0, lz >= 0.0 ? 1.0 : -1.0};
  }
}

Vec3 mat_vec(const Mat3& R, const Vec3& v) {
  return {R[0] * v[0] + R[1] * v[1] + R[2] * v[2], R[3] * v[0] + R[4] * v[1] + R[5] * v[2],
          R[6] * v[0] + R[7] * v[1] + R[8] * v[2]};
}
Vec3 mat_t_vec(const Mat3& R, const Vec3& v) {
  return {R[0] * v[0] + R[3] * v[1] + R[6] * v[2], R[1] * v[0] + R[4] * v[1] + R[7] * v[2],
          R[2] * v[0] + R[5] * v[1] + R[8] * v[2]};
}

void require(bool ok, const char* what) {
  if (!ok)
    throw std::invalid_argument(std::string("ibm::PitchedBladeTurbine: ") + what);
}

} // namespace

double PitchedBladeTurbine::blade_projected_height() const {
  return blade_width * std::sin(pitch) + blade_thickness * std::cos(pitch);
}

double PitchedBladeTurbine::tip_radius() const {
  const double cu = 0.5 * (blade_width * std::cos(pitch) + blade_thickness * std::sin(pitch));
  return std::hypot(0.5 * diameter, cu);
}

void PitchedBladeTurbine::validate() const {
  require(diameter > 0.0 && blade_width > 0.0 && blade_thickness > 0.0 && hub_diameter > 0.0 &&
              hub_height > 0.0 && shaft_diameter > 0.0,
          "all sizes must be > 0");
  require(blade_count >= 2 && blade_count <= 16, "blade_count must be in [2, 16]");
  require(pitch > 0.0 && pitch < 0.5 * pi, "pitch must be in (0, pi/2)");
  require(blade_thickness < blade_width, "blade_thickness must be < blade_width");
  const double Rh = 0.5 * hub_diameter;
  const double cu = 0.5 * (blade_width * std::cos(pitch) + blade_thickness * std::sin(pitch));
  require(cu < Rh, "the blade cross-section must fit in the hub: (W cos a + t sin a)/2 < hub_diameter/2");
  require(blade_projected_height() < hub_height, "the blade's projected height must be < hub_height");
  const double sn = std::sin(pi / blade_count);
  require(blade_thickness / (2.0 * std::sin(pitch) * sn * sn) < Rh,
          "neighbouring blades must meet only inside the hub: t / (2 sin a sin^2(pi/n)) < hub_diameter/2");
  require(hub_diameter < diameter, "hub_diameter must be < diameter");
  require(shaft_diameter < hub_diameter, "shaft_diameter must be < hub_diameter");
  require(shaft_top > 0.5 * hub_height, "shaft_top must be above the hub (> hub_height/2)");
}

PitchedBladeTurbine standard_pitched_blade_turbine(double diameter, double shaft_diameter, double shaft_top) {
  PitchedBladeTurbine g;
  g.diameter = diameter;
  g.blade_count = 4;
  g.pitch = pi / 4.0;
  g.blade_width = 0.2 * diameter;
  g.blade_thickness = 0.021 * diameter; // the paper, Fig. 1 caption
  g.hub_diameter = 0.2 * diameter;
  g.hub_height = 0.2 * diameter;
  g.shaft_diameter = shaft_diameter;
  g.shaft_top = shaft_top;
  return g;
}

PitchedBladeTurbine with_shaft_for_volume(PitchedBladeTurbine g, double target_volume) {
  const double length = g.shaft_top - 0.5 * g.hub_height;
  require(length > 0.0, "shaft_top must be above the hub (> hub_height/2)");
  // The volume without the shaft above the hub does not depend on d_s (the shaft's part below the
  // hub top lies in the hub).
  PitchedBladeTurbine probe = g;
  probe.shaft_diameter = 0.5 * g.hub_diameter; // any valid value: only to evaluate the rest
  const double rest =
      pitched_blade_turbine_volume(probe) - pi * 0.0625 * g.hub_diameter * g.hub_diameter * length;
  const double shaft = target_volume - rest;
  require(shaft > 0.0, "the target volume is smaller than blades plus hub");
  g.shaft_diameter = 2.0 * std::sqrt(shaft / (pi * length));
  require(g.shaft_diameter < g.hub_diameter, "the target volume needs a shaft wider than the hub");
  return g;
}

PitchedBladeTurbine derksen2012_turbine(double tank_side) {
  require(tank_side > 0.0, "tank_side must be > 0");
  const double L = tank_side;
  // D = 2L/5; the lid at z = H = 5L/6, the impeller centre at H/2, so the shaft ends 5L/12 above it.
  PitchedBladeTurbine g = standard_pitched_blade_turbine(0.4 * L, 0.1 * L, 5.0 * L / 12.0);
  return with_shaft_for_volume(g, 0.0018 * L * L * L);
}

double pitched_blade_turbine_volume(const PitchedBladeTurbine& g) {
  g.validate();
  const double Rh = 0.5 * g.hub_diameter, Rs = 0.5 * g.shaft_diameter;
  const double hub = pi * Rh * Rh * g.hub_height;
  const double shaft = pi * Rs * Rs * (g.shaft_top - 0.5 * g.hub_height);
  // Each blade's volume inside the hub: over its cross-section, ρ runs from 0 to √(R_h² - u²).
  const double inside = chord_integral(
      g, [&](double u) { return int_root(Rh, u); }, [&](double u) { return int_u_root(Rh, u); });
  const double blade = g.blade_width * g.blade_thickness * 0.5 * g.diameter - inside;
  return hub + shaft + g.blade_count * blade;
}

double ImpellerArea::total() const {
  return blade_faces + blade_edges + blade_tips + hub_side + hub_bottom + hub_top + shaft_side;
}

ImpellerArea pitched_blade_turbine_area(const PitchedBladeTurbine& g) {
  g.validate();
  const double Rh = 0.5 * g.hub_diameter, Rs = 0.5 * g.shaft_diameter;
  const double ca = std::cos(g.pitch), sa = std::sin(g.pitch);
  const double W = g.blade_width, t = g.blade_thickness, len = 0.5 * g.diameter;
  const int n = g.blade_count;
  ImpellerArea a;
  // Large faces m = ±t/2: u = -s cos α ± (t/2) sin α over s ∈ [-W/2, W/2].
  for (double m : {-0.5 * t, 0.5 * t})
    a.blade_faces += len * W - face_inside_hub(Rh, m * sa - 0.5 * W * ca, m * sa + 0.5 * W * ca, ca);
  // Edge faces s = ±W/2: u = ∓(W/2) cos α + m sin α over m ∈ [-t/2, t/2].
  for (double s : {-0.5 * W, 0.5 * W})
    a.blade_edges += len * t - face_inside_hub(Rh, -s * ca - 0.5 * t * sa, -s * ca + 0.5 * t * sa, sa);
  a.blade_faces *= n;
  a.blade_edges *= n;
  a.blade_tips = n * W * t;
  // A blade's footprint on the hub side: at offset u the cylinder point is at azimuth asin(u/R_h)
  // from the blade's, and R_h dφ = R_h du / √(R_h² - u²).
  const double footprint = chord_integral(
      g, [&](double u) { return int_inv_root(Rh, u); }, [&](double u) { return int_u_inv_root(Rh, u); });
  a.hub_side = 2.0 * pi * Rh * g.hub_height - n * footprint;
  a.hub_bottom = pi * Rh * Rh;
  a.hub_top = pi * (Rh * Rh - Rs * Rs);
  a.shaft_side = 2.0 * pi * Rs * (g.shaft_top - 0.5 * g.hub_height);
  return a;
}

// ---------------------------------------------------------------------------------------------
// Distance queries

PitchedBladeTurbineShape::PitchedBladeTurbineShape(const PitchedBladeTurbine& g) : g_(g) {
  g.validate();
  const double ca = std::cos(g.pitch), sa = std::sin(g.pitch);
  plates_.resize(static_cast<std::size_t>(g.blade_count));
  for (int k = 0; k < g.blade_count; ++k) {
    const double th = 2.0 * pi * k / g.blade_count;
    const Vec3 er{std::cos(th), std::sin(th), 0.0}, et{-std::sin(th), std::cos(th), 0.0};
    Plate& p = plates_[k];
    p.radial = er;
    p.width = {-ca * et[0], -ca * et[1], sa};
    p.normal = {sa * et[0], sa * et[1], ca};
  }
  half_length_ = 0.25 * g.diameter;
  half_width_ = 0.5 * g.blade_width;
  half_thickness_ = 0.5 * g.blade_thickness;
  hub_radius_ = 0.5 * g.hub_diameter;
  hub_half_height_ = 0.5 * g.hub_height;
  shaft_radius_ = 0.5 * g.shaft_diameter;
  shaft_centre_ = 0.5 * g.shaft_top;
  shaft_half_length_ = 0.5 * g.shaft_top;
  blade_radius_ = g.tip_radius();
  blade_half_height_ = 0.5 * g.blade_projected_height();
  rotor_radius_ = std::max(blade_radius_, hub_radius_);
}

ImpellerSurfacePoint PitchedBladeTurbineShape::closest(const Vec3& x) const {
  ImpellerSurfacePoint best;
  cylinder_distance(x, hub_radius_, 0.0, hub_half_height_, best.distance, best.normal);
  best.part = ImpellerPart::hub;
  double d;
  Vec3 n;
  cylinder_distance(x, shaft_radius_, shaft_centre_, shaft_half_length_, d, n);
  if (d < best.distance) {
    best.distance = d;
    best.normal = n;
    best.part = ImpellerPart::shaft;
  }
  // The blades lie in the cylinder ρ ≤ tip radius, |z| ≤ projected height / 2; the distance to it
  // is a lower bound on the distance to every blade, so they cannot be nearer than `best` if
  // that bound is positive and not below it.
  const double rho = std::hypot(x[0], x[1]);
  const double bound = std::hypot(clip0(rho - blade_radius_), clip0(std::fabs(x[2]) - blade_half_height_));
  if (bound > 0.0 && best.distance <= bound)
    return best;
  const double h[3] = {half_length_, half_width_, half_thickness_};
  for (std::size_t k = 0; k < plates_.size(); ++k) {
    const Plate& p = plates_[k];
    const double l[3] = {dot(x, p.radial) - half_length_, dot(x, p.width), dot(x, p.normal)};
    double nl[3];
    box_distance(l, h, d, nl);
    if (d < best.distance) {
      best.distance = d;
      for (int i = 0; i < 3; ++i)
        best.normal[i] = nl[0] * p.radial[i] + nl[1] * p.width[i] + nl[2] * p.normal[i];
      best.part = ImpellerPart::blade;
      best.blade = static_cast<int>(k);
    }
  }
  return best;
}

bool PitchedBladeTurbineShape::near(const Vec3& x, double margin) const {
  const double rho = std::hypot(x[0], x[1]), m2 = margin * margin;
  auto within = [&](double dr, double dz) { return dr * dr + dz * dz <= m2; };
  return within(clip0(rho - rotor_radius_), clip0(std::fabs(x[2]) - hub_half_height_)) ||
         within(clip0(rho - shaft_radius_), clip0(std::fabs(x[2] - shaft_centre_) - shaft_half_length_));
}

ImpellerSurfacePoint PitchedBladeTurbineShape::closest_lab(const Vec3& x, const Vec3& c,
                                                           const Mat3& R) const {
  ImpellerSurfacePoint p = closest(mat_t_vec(R, {x[0] - c[0], x[1] - c[1], x[2] - c[2]}));
  p.normal = mat_vec(R, p.normal);
  return p;
}

bool PitchedBladeTurbineShape::near_lab(const Vec3& x, const Vec3& c, const Mat3& R, double margin) const {
  return near(mat_t_vec(R, {x[0] - c[0], x[1] - c[1], x[2] - c[2]}), margin);
}

// ---------------------------------------------------------------------------------------------
// Markers

namespace {

struct MarkerWriter {
  ImpellerMarkers& out;
  void add(const Vec3& x, double area, ImpellerSurface s, int blade) {
    out.markers.add(x, area);
    out.surface.push_back(s);
    out.blade.push_back(static_cast<std::int8_t>(blade));
  }
};

// Concentric rings on the horizontal annulus r_in ≤ r ≤ r_out at height z; each ring's area
// 2π r dr shared equally by its markers.
void add_rings(MarkerWriter& w, double r_in, double r_out, double z, double spacing, ImpellerSurface s) {
  const int nr = steps(r_out - r_in, spacing);
  const double dr = (r_out - r_in) / nr;
  for (int i = 0; i < nr; ++i) {
    const double r = r_in + (i + 0.5) * dr;
    const int na = steps(2.0 * pi * r, spacing);
    const double area = 2.0 * pi * r * dr / na, phase = golden_angle * i;
    for (int j = 0; j < na; ++j) {
      const double phi = phase + 2.0 * pi * (j + 0.5) / na;
      w.add({r * std::cos(phi), r * std::sin(phi), z}, area, s, -1);
    }
  }
}

} // namespace

ImpellerMarkers pitched_blade_turbine_markers(const PitchedBladeTurbine& g, double spacing) {
  g.validate();
  if (!(spacing > 0.0))
    throw std::invalid_argument("ibm::pitched_blade_turbine_markers: spacing must be > 0");
  ImpellerMarkers out;
  MarkerWriter w{out};
  const double ca = std::cos(g.pitch), sa = std::sin(g.pitch);
  const double W = g.blade_width, t = g.blade_thickness, tip = 0.5 * g.diameter;
  const double Rh = 0.5 * g.hub_diameter, Rs = 0.5 * g.shaft_diameter, hz = 0.5 * g.hub_height;
  const int n = g.blade_count;

  for (int k = 0; k < n; ++k) {
    const double th = 2.0 * pi * k / n;
    const Vec3 er{std::cos(th), std::sin(th), 0.0}, et{-std::sin(th), std::cos(th), 0.0};
    // Blade point ρ e_r + s w + m p = ρ e_r + u e_θ + z e_z.
    auto point = [&](double rho, double s, double m) {
      const double u = -s * ca + m * sa, z = s * sa + m * ca;
      return Vec3{rho * er[0] + u * et[0], rho * er[1] + u * et[1], z};
    };
    // A line along e_r at cross-section (s, m), exposed from the hub surface √(R_h² - u²) to the
    // tip, carrying the area `width` × its length.
    auto radial_row = [&](double s, double m, double width, ImpellerSurface surf) {
      const double u = -s * ca + m * sa;
      const double root = std::sqrt(clip0(Rh * Rh - u * u));
      const int nrho = steps(tip - root, spacing);
      const double drho = (tip - root) / nrho;
      for (int j = 0; j < nrho; ++j)
        w.add(point(root + (j + 0.5) * drho, s, m), width * drho, surf, k);
    };
    const int ns = steps(W, spacing), nm = steps(t, spacing);
    const double ds = W / ns, dm = t / nm;
    for (int i = 0; i < ns; ++i) {
      const double s = -0.5 * W + (i + 0.5) * ds;
      radial_row(s, -0.5 * t, ds, ImpellerSurface::blade_pressure_face);
      radial_row(s, 0.5 * t, ds, ImpellerSurface::blade_suction_face);
    }
    for (int i = 0; i < nm; ++i) {
      const double m = -0.5 * t + (i + 0.5) * dm;
      radial_row(0.5 * W, m, dm, ImpellerSurface::blade_leading_edge);
      radial_row(-0.5 * W, m, dm, ImpellerSurface::blade_trailing_edge);
    }
    for (int i = 0; i < ns; ++i)
      for (int j = 0; j < nm; ++j)
        w.add(point(tip, -0.5 * W + (i + 0.5) * ds, -0.5 * t + (j + 0.5) * dm), ds * dm,
              ImpellerSurface::blade_tip, k);
  }

  // Hub side, rows in z. At height z a blade occupies the horizontal offsets u where the rectangle
  // |s| ≤ W/2, |m| ≤ t/2 (s = -u cos α + z sin α, m = u sin α + z cos α) holds, i.e. the azimuths
  // θ_k + asin(u/R_h) over that range: the same interval relative to every blade.
  {
    const int nz = steps(g.hub_height, spacing);
    const double dz = g.hub_height / nz;
    for (int i = 0; i < nz; ++i) {
      const double z = -hz + (i + 0.5) * dz;
      const double ulo = std::max((z * sa - 0.5 * W) / ca, (-0.5 * t - z * ca) / sa);
      const double uhi = std::min((z * sa + 0.5 * W) / ca, (0.5 * t - z * ca) / sa);
      double a0 = 0.0, arc = 2.0 * pi; // exposed arc per blade sector, starting angle
      int sectors = 1;
      if (ulo < uhi) {
        const double alo = std::asin(ulo / Rh), ahi = std::asin(uhi / Rh);
        a0 = ahi;
        arc = 2.0 * pi / n - (ahi - alo);
        sectors = n;
      }
      for (int k = 0; k < sectors; ++k) {
        const double start = a0 + 2.0 * pi * k / n;
        const int na = steps(Rh * arc, spacing);
        const double da = arc / na;
        for (int j = 0; j < na; ++j) {
          const double phi = start + (j + 0.5) * da;
          w.add({Rh * std::cos(phi), Rh * std::sin(phi), z}, Rh * da * dz, ImpellerSurface::hub_side, -1);
        }
      }
    }
  }
  add_rings(w, 0.0, Rh, -hz, spacing, ImpellerSurface::hub_bottom);
  add_rings(w, Rs, Rh, hz, spacing, ImpellerSurface::hub_top);

  // Shaft side from the hub top to the lid.
  {
    const double length = g.shaft_top - hz;
    const int nz = steps(length, spacing), na = std::max(3, steps(2.0 * pi * Rs, spacing));
    const double dz = length / nz, da = 2.0 * pi / na;
    for (int i = 0; i < nz; ++i) {
      const double z = hz + (i + 0.5) * dz;
      for (int j = 0; j < na; ++j) {
        const double phi = (j + 0.5) * da;
        w.add({Rs * std::cos(phi), Rs * std::sin(phi), z}, Rs * da * dz, ImpellerSurface::shaft_side, -1);
      }
    }
  }
  return out;
}

} // namespace lbmix::ibm
