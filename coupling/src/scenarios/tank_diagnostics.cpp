// The diagnostics of Derksen (2012) for the stirred tank: see tank_diagnostics.hpp for what is
// written where. This file says how each figure's quantity is measured and why that way.
//
// Cost. Everything that runs every step is O(M) over the spheres (the torque and contact sums, the
// near-bottom tracking of Fig. 11); the rest runs at sample steps (every interval_revolutions) or at
// the phase-locked steps of Fig. 12 and touches only planes (O(L H) nodes) and the spheres. The
// fluid velocity is computed from the populations only where it is read: the nodes of the vertical
// mid-plane at samples of the average window, and the whole box at the (two) slip times of Fig. 4.
// A sample of the base case (L = 360) thus costs well under a step of its 38.9 M cells.
//
// Determinism. Every sum is taken in a fixed order (spheres in index order, samples in step order);
// the loops that run in parallel write one node (or one sphere) each, so the datasets do not
// depend on the thread count, and a checkpoint holds every accumulator, so that a resumed run
// writes the same bits.
#include "coupling/scenarios/tank_diagnostics.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace lbmix::coupling {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// Tolerance (in steps) for a window bound given in revolutions that falls on a step.
constexpr double step_tolerance = 1e-6;

// "tN_18_20", "tN_0p5_1": a group name for a time or window in revolutions.
std::string tn_name(double t) {
  std::string s = fmt::format("{:g}", t);
  std::replace(s.begin(), s.end(), '.', 'p');
  std::replace(s.begin(), s.end(), '-', 'm');
  return s;
}

// Log-spaced histogram bins, `per_decade` to a decade, from 10^lo to 10^hi.
struct LogBins {
  double lo = 0;
  int per_decade = 10;
  int count = 0;
  int bin(double v) const { return int(std::floor(double(per_decade) * (std::log10(v) - lo))); }
  std::vector<double> edges() const {
    std::vector<double> e(std::size_t(count) + 1);
    for (int k = 0; k <= count; ++k)
      e[std::size_t(k)] = std::pow(10.0, lo + double(k) / double(per_decade));
    return e;
  }
};

// A still period of steps [a, b] clipped to the window [w0, w1]: its length in steps (0 if it does
// not meet the window) and whether the clipping cut it.
struct Clipped {
  long long steps = 0;
  bool censored = false;
};
Clipped clip_period(long long a, long long b, long long w0, long long w1) {
  const long long lo = std::max(a, w0), hi = std::min(b, w1);
  if (hi < lo)
    return {};
  return {hi - lo + 1, lo != a || hi != b};
}

} // namespace

double sphere_slab_volume(double zc, double a, double z1, double z2) {
  // pi * integral of (a^2 - u^2) du over the part of [z1 - zc, z2 - zc] inside [-a, a].
  const double u1 = std::clamp(z1 - zc, -a, a), u2 = std::clamp(z2 - zc, -a, a);
  if (!(u2 > u1))
    return 0.0;
  auto prim = [a](double u) { return a * a * u - u * u * u / 3.0; };
  return pi * (prim(u2) - prim(u1));
}

double cap_volume_fraction(double x) {
  // Cap of height h = x a: pi h^2 (3a - h)/3 over (4/3) pi a^3.
  x = std::clamp(x, 0.0, 2.0);
  return x * x * (3.0 - x) / 4.0;
}

bool at_impeller_position(long long step, double spr, double position_degrees, int blades,
                          double initial_degrees) {
  const double passage = spr / double(std::max(blades, 1)); // steps per blade passage
  const double d = double(step) - (position_degrees + initial_degrees) * spr / 360.0;
  const double r = d - passage * std::floor(d / passage + 0.5);
  return r >= -0.5 && r < 0.5;
}

struct TankDiagnostics::Impl {
  RunOutput& out;
  const TankGeometry& g;
  TankDiagnosticsConfig cfg;
  std::size_t impeller;
  ibm::PitchedBladeTurbineShape shape;

  // Derived at construction.
  int L = 0, H = 0, K = 1; // tank width, height (nodes), kinds of sphere
  double spr = 0;          // steps per revolution
  long long interval = 1;  // steps between samples
  long long avg_first = 0, avg_last = -1;
  int mid_row = 0;                 // node row y of the vertical mid-plane
  double bottom_z = 0;             // lattice z of the plane z_p = a0 (Fig. 6 bottom)
  double edge_z = 0;               // lattice z of the impeller's lower blade edge (Fig. 12)
  std::vector<double> slab_volume; // per node layer: L^2 less the impeller's volume in it
  LogBins speed_bins{-5.0, 10, 50}, still_bins;

  // Series (Figs. 3, 9, 14) and summary.
  long long spheres = 0, last_step = -1, samples = 0;
  double z_initial = nan, z_max = -1.0, tn_at_max = nan, z_last = nan, rms_last = nan;
  std::vector<double> z_kind_last, z_window_sum_kind;
  double z_window_sum = 0;
  long long z_window_count = 0;
  double torque_interval = 0, torque_window = 0, torque_run = 0;
  long long torque_interval_n = 0, torque_window_n = 0, torque_run_n = 0;
  long long contacts = 0, contacts_interval = 0, in_contact_last = 0;
  double overlap_max = 0, overlap_interval = 0;
  bool series_described = false; // not checkpointed: the attribute is set again, idempotently

  // Profiles (Figs. 5, 10, 15): per window, per kind (and all, row K) and node layer, sums over
  // samples of the solids volume, and of it times |u_p| and |omega_p|.
  struct Profile {
    std::string name;
    long long first = 0, last = -1;
    std::vector<double> volume, speed, spin; // [(K+1) * H]
    long long samples = 0;
    bool dirty = false;
  };
  std::vector<Profile> profiles; // the initial state first, then cfg.profile_windows

  // Planes (Figs. 6, 7), over the average window: counts of samples a node was solid / liquid and
  // sums of the speeds seen there.
  std::vector<std::int64_t> mid_solid, mid_liquid, bottom_solid;       // [H*L], [H*L], [L*L]
  std::vector<double> mid_liquid_speed, mid_liquid_u, mid_solid_speed; // [H*L], [H*L*3], [H*L]
  long long plane_samples = 0;
  bool planes_dirty = false;

  // Angle-resolved plane (Fig. 12).
  std::vector<std::int64_t> angle_solid; // [L*L]
  std::vector<double> angle_uz;          // [L*L]
  long long angle_samples = 0;
  bool angle_dirty = false;

  // Near the bottom (Fig. 11), over the average window.
  std::vector<std::int64_t> speed_counts, still_counts, still_censored;
  long long speed_above = 0, near_steps = 0, sphere_steps = 0, window_steps = 0, still_periods = 0;
  std::vector<std::int64_t> still_start; // per sphere: first step of its current still period, or -1
  bool still_closed = false;             // the window's end has been reached and its periods closed
  bool near_dirty = false;

  // Slip Reynolds numbers (Fig. 4), per slip time.
  struct Slip {
    double time = 0;
    long long step = 0;
    bool done = false;
    std::vector<double> re3, re4, type;
  };
  std::vector<Slip> slips;

  // Scratch (not state).
  std::vector<int> owner;            // plane rasterisation
  std::vector<std::uint8_t> solid3d; // slip: per cell solid (a sphere or the impeller)

  Impl(RunOutput& o, const TankGeometry& geom, const TankDiagnosticsConfig& c, std::size_t imp)
      : out(o), g(geom), cfg(c), impeller(imp), shape(geom.impeller) {
    L = g.width;
    H = g.height;
    K = std::max<int>(1, int(g.spheres_per_kind.size()));
    spr = g.steps_per_revolution;
    if (!(L > 0 && H > 0 && spr > 0 && g.tip_speed > 0 && g.angular_velocity > 0 && g.a0 > 0 &&
          g.impeller_diameter > 0))
      throw InputError("tank diagnostics: the geometry needs L, H, a0, D, steps per revolution, Omega and "
                       "the tip speed above 0");
    if (!(cfg.interval_revolutions > 0))
      throw InputError("tank diagnostics: diagnostics.interval_revolutions must be above 0");
    interval = std::max<long long>(1, std::llround(cfg.interval_revolutions * spr));
    avg_first = first_after(cfg.average_window[0]);
    avg_last = last_at(cfg.average_window[1]);
    // The vertical mid-plane y = (L - 1)/2: a node row for odd L; for even L the row L/2, half a
    // spacing off the plane (the solids and the liquid are sampled on the same nodes).
    mid_row = L / 2;
    // Heights above the floor are z + 1/2 (the floor is the half-way plane z = -1/2).
    bottom_z = g.a0 - 0.5;
    edge_z = g.impeller_centre[2] - 0.5 * g.impeller.blade_projected_height();
    build_slab_volume();
    z_kind_last.assign(std::size_t(K), nan);
    z_window_sum_kind.assign(std::size_t(K), 0.0);
    const std::size_t prof = std::size_t(K + 1) * std::size_t(H);
    auto add_profile = [&](std::string name, long long first, long long last) {
      Profile p;
      p.name = std::move(name);
      p.first = first;
      p.last = last;
      p.volume.assign(prof, 0.0);
      p.speed.assign(prof, 0.0);
      p.spin.assign(prof, 0.0);
      profiles.push_back(std::move(p));
    };
    add_profile("initial", 0, 0);
    // Figs. 10 and 15 are profiles over the average window: it is a profile window too.
    auto windows = cfg.profile_windows;
    if (std::find(windows.begin(), windows.end(), cfg.average_window) == windows.end())
      windows.push_back(cfg.average_window);
    for (const auto& w : windows)
      add_profile(fmt::format("tN_{}_{}", tn_name(w[0]), tn_name(w[1])), first_after(w[0]), last_at(w[1]));
    const std::size_t xz = std::size_t(L) * std::size_t(H), xy = std::size_t(L) * std::size_t(L);
    mid_solid.assign(xz, 0);
    mid_liquid.assign(xz, 0);
    mid_liquid_speed.assign(xz, 0.0);
    mid_liquid_u.assign(3 * xz, 0.0);
    mid_solid_speed.assign(xz, 0.0);
    bottom_solid.assign(xy, 0);
    angle_solid.assign(xy, 0);
    angle_uz.assign(xy, 0.0);
    // Still times from one step to the window's length (10 bins a decade).
    const double window_rev = std::max(cfg.average_window[1] - cfg.average_window[0], 1.0 / spr);
    still_bins.lo = std::floor(std::log10(1.0 / spr));
    still_bins.count = int(10.0 * (std::ceil(std::log10(window_rev) + 1e-9) - still_bins.lo));
    speed_counts.assign(std::size_t(speed_bins.count) + 1, 0); // bin 0: below 10^-5 (rest included)
    still_counts.assign(std::size_t(still_bins.count), 0);
    still_censored.assign(std::size_t(still_bins.count), 0);
    for (double t : cfg.slip_times)
      slips.push_back({t, std::llround(t * spr), false, {}, {}, {}});
  }

  long long first_after(double t) const { return (long long)std::floor(t * spr + step_tolerance) + 1; }
  long long last_at(double t) const { return (long long)std::floor(t * spr + step_tolerance); }
  double tn(long long step) const { return double(step) / spr; }
  bool in_average(long long step) const { return step >= avg_first && step <= avg_last; }

  // The impeller's volume in each node layer (z in [k - 1/2, k + 1/2]), so that a slab's solids
  // fraction is over its liquid + solid volume (the paper's phi excludes V_i). Hub and shaft are
  // coaxial cylinders: their share of a layer is exact (area times the overlap of heights). A blade
  // (pitched_blade_turbine.hpp: the points rho e_r + s w + m p, 0 <= rho <= D/2, |s| <= W/2,
  // |m| <= t/2) cut at height z is the strip 0 <= rho <= D/2, u1 <= u <= u2 of the horizontal plane
  // (u along e_theta; [u1, u2] the chord at height z of the blade's tilted cross-section), and its
  // part outside the hub has the area (D/2)(u2 - u1) - integral of sqrt(R_h^2 - u^2) du; blades meet
  // only inside the hub and stay within its height (validate()), so the blades add n times that. A
  // grid of points would alias with the thin strips (t = 0.4 at L = 48); this is exact in the plane
  // and integrated over z by the midpoint rule (64 heights a layer; the area is continuous in z).
  // The impeller turns about the vertical axis, so the result holds at every angle; it assumes the
  // body frame's z is the lab's (the tank's impeller).
  void build_slab_volume() {
    const auto& p = g.impeller;
    const double rh = 0.5 * p.hub_diameter, hh = 0.5 * p.hub_height, rs = 0.5 * p.shaft_diameter;
    const double blade_half = 0.5 * p.blade_projected_height();
    const double ca = std::cos(p.pitch), sa = std::sin(p.pitch), hw = 0.5 * p.blade_width,
                 ht = 0.5 * p.blade_thickness;
    // The blade cross-section's corners in (z, u) = (s sin a + m cos a, -s cos a + m sin a).
    std::array<std::array<double, 2>, 4> corner;
    const double sm[4][2] = {{-hw, -ht}, {hw, -ht}, {hw, ht}, {-hw, ht}};
    for (int c = 0; c < 4; ++c)
      corner[std::size_t(c)] = {sm[c][0] * sa + sm[c][1] * ca, -sm[c][0] * ca + sm[c][1] * sa};
    auto root = [rh](double u) { // integral of sqrt(R_h^2 - u^2)
      const double v = std::clamp(u, -rh, rh);
      return 0.5 * (v * std::sqrt(rh * rh - v * v) + rh * rh * std::asin(v / rh));
    };
    auto blades = [&](double z) {
      double u1 = 1e300, u2 = -1e300;
      for (int c = 0; c < 4; ++c) {
        const auto& a = corner[std::size_t(c)];
        const auto& b = corner[std::size_t((c + 1) % 4)];
        if ((z - a[0]) * (z - b[0]) > 0 || a[0] == b[0])
          continue;
        const double u = a[1] + (z - a[0]) / (b[0] - a[0]) * (b[1] - a[1]);
        u1 = std::min(u1, u);
        u2 = std::max(u2, u);
      }
      if (!(u2 > u1))
        return 0.0;
      return double(p.blade_count) * (0.5 * p.diameter * (u2 - u1) - (root(u2) - root(u1)));
    };
    auto overlap = [](double a0, double a1, double b0, double b1) {
      return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
    };
    slab_volume.assign(std::size_t(H), double(L) * double(L));
    const double cz = g.impeller_centre[2];
    constexpr int heights = 64;
    for (int k = 0; k < H; ++k) {
      const double z0 = k - 0.5 - cz, z1 = z0 + 1.0; // the layer in body-frame heights
      double v = pi * rh * rh * overlap(z0, z1, -hh, hh) + pi * rs * rs * overlap(z0, z1, hh, p.shaft_top);
      if (z1 > -blade_half && z0 < blade_half)
        for (int q = 0; q < heights; ++q)
          v += blades(z0 + (q + 0.5) / heights) / heights;
      slab_volume[std::size_t(k)] -= v;
    }
  }

  int kind_of(const SystemState& s, std::size_t i) const {
    const int t = s.spheres.type[i];
    if (t < 0 || t >= K)
      throw InputError(
          fmt::format("tank diagnostics: sphere {} has type {}, but the tank has {} kind(s)", i, t, K));
    return t;
  }
  double height(const SystemState& s, std::size_t i) const { return s.spheres.position[i][2] + 0.5; }
  bool near_bottom(const SystemState& s, std::size_t i) const {
    // Fig. 11: "the surface of the particle is within 1% of its radius away from the bottom": z_p <=
    // 1.01 a with the sphere's own radius (a0 for the monodisperse cases of the figure).
    return height(s, i) <= cfg.near_bottom_over_a0 * s.spheres.radius[i];
  }
  // The fluid's torque on the impeller about its axis, positive when it opposes the rotation: the
  // torque the impeller must exert on the fluid, whose power is Omega times it.
  double axis_torque(const SystemState& s) const {
    const std::size_t b = impeller;
    Eigen::Vector3d w(s.bodies.omega[0][b], s.bodies.omega[1][b], s.bodies.omega[2][b]);
    const Eigen::Vector3d axis = w.norm() > 0 ? Eigen::Vector3d(w / w.norm()) : Eigen::Vector3d(0, 0, -1);
    const Eigen::Vector3d t(s.loads.torque[0][b], s.loads.torque[1][b], s.loads.torque[2][b]);
    return -t.dot(axis);
  }
  // N_p = P/(rho N^3 D^5), P = Omega T (rho = 1 in lattice units).
  double power_number(double torque) const {
    const double N = 1.0 / spr, D = g.impeller_diameter;
    return g.angular_velocity * torque / (N * N * N * std::pow(D, 5));
  }
  double blade0_initial_degrees(const SystemState& s) const {
    const auto& r = s.body_info.at(impeller).orientation0;
    return std::atan2(r[3], r[0]) * 180.0 / pi; // azimuth of R0 e_x, counter-clockwise from +x
  }

  // --- per step -----------------------------------------------------------------------------

  void track_still(const SystemState& s, long long n) {
    const std::size_t m = s.spheres.size();
    if (still_start.size() != m)
      still_start.assign(m, -1);
    const double still = cfg.still_speed_over_tip * g.tip_speed;
    const bool window = in_average(n);
    for (std::size_t i = 0; i < m; ++i) {
      const bool near = near_bottom(s, i);
      const double speed = s.spheres.velocity[i].norm();
      if (window) {
        ++sphere_steps;
        if (near) {
          ++near_steps;
          const double v = speed / g.tip_speed;
          const int b = v < 1e-5 ? 0 : 1 + speed_bins.bin(v);
          if (b > speed_bins.count)
            ++speed_above;
          else
            ++speed_counts[std::size_t(std::max(b, 0))];
        }
      }
      const bool is_still = near && speed <= still;
      auto& st = still_start[i];
      if (is_still && st < 0)
        st = n;
      else if (!is_still && st >= 0) {
        // The period was steps [st, n - 1]; one ending at the window's last step or later was
        // closed there already.
        if (!still_closed && n - 1 >= avg_first)
          record_still(clip_period(st, n - 1, avg_first, avg_last), still_counts, still_censored);
        st = -1;
      }
    }
    if (window)
      ++window_steps;
    if (n == avg_last && !still_closed) {
      // Open periods at the window's end are closed there: their tau is a lower bound (censored).
      for (std::size_t i = 0; i < m; ++i)
        if (still_start[i] >= 0)
          record_still(open_period(still_start[i], n), still_counts, still_censored);
      still_closed = true;
    }
    if (window)
      near_dirty = true;
  }

  // A period still open at step `now`: clipped to the window and censored (it may go on).
  Clipped open_period(long long start, long long now) const {
    Clipped c = clip_period(start, now, avg_first, avg_last);
    c.censored = true;
    return c;
  }

  void record_still(const Clipped& c, std::vector<std::int64_t>& counts,
                    std::vector<std::int64_t>& censored) {
    if (c.steps <= 0)
      return;
    const int b = std::clamp(still_bins.bin(double(c.steps) / spr), 0, still_bins.count - 1);
    ++counts[std::size_t(b)];
    if (c.censored)
      ++censored[std::size_t(b)];
    if (&counts == &still_counts)
      ++still_periods;
  }

  // --- samples ------------------------------------------------------------------------------

  void sample_series(const SystemState& s, long long n, bool initial) {
    const auto& sp = s.spheres;
    const std::size_t m = sp.size();
    // Mass-weighted mean and rms of z_p (Fig. 3: 1/M sum z_pi for equal spheres; Fig. 14 bottom:
    // the solids-mass-weighted mean), in total and per kind.
    std::vector<double> wsum(std::size_t(K + 1), 0.0), zsum(std::size_t(K + 1), 0.0),
        vsum(std::size_t(K + 1), 0.0);
    for (std::size_t i = 0; i < m; ++i) {
      const double w = sp.mass(i), z = height(s, i);
      const int k = kind_of(s, i);
      for (std::size_t r : {std::size_t(k), std::size_t(K)}) {
        wsum[r] += w;
        zsum[r] += w * z;
      }
    }
    std::vector<double> mean(std::size_t(K + 1), nan), rms(std::size_t(K + 1), nan);
    for (std::size_t r = 0; r <= std::size_t(K); ++r)
      if (wsum[r] > 0)
        mean[r] = zsum[r] / wsum[r];
    for (std::size_t i = 0; i < m; ++i) {
      const double w = sp.mass(i), z = height(s, i);
      const int k = kind_of(s, i);
      for (std::size_t r : {std::size_t(k), std::size_t(K)})
        vsum[r] += w * (z - mean[r]) * (z - mean[r]);
    }
    for (std::size_t r = 0; r <= std::size_t(K); ++r)
      if (wsum[r] > 0)
        rms[r] = std::sqrt(vsum[r] / wsum[r]);
    long long near = 0;
    for (std::size_t i = 0; i < m; ++i)
      near += near_bottom(s, i) ? 1 : 0;
    const double Hd = double(H), zbar = mean[std::size_t(K)] / Hd, zrms = rms[std::size_t(K)] / Hd;
    const double torque = torque_interval_n > 0 ? torque_interval / double(torque_interval_n) : nan;

    std::vector<double> row{double(n), tn(n), zbar, zrms};
    std::string cols = "step,tN,z_mean_over_H,z_rms_over_H";
    std::vector<Quantity> q{Quantity::time, Quantity::dimensionless, Quantity::dimensionless,
                            Quantity::dimensionless};
    for (int k = 0; k < K; ++k) {
      row.push_back(mean[std::size_t(k)] / Hd);
      row.push_back(rms[std::size_t(k)] / Hd);
      cols += fmt::format(",z_mean_over_H_kind{0},z_rms_over_H_kind{0}", k);
      q.insert(q.end(), 2, Quantity::dimensionless);
    }
    row.insert(row.end(), {power_number(torque), torque, double(in_contact_last), double(contacts_interval),
                           cap_volume_fraction(overlap_interval), overlap_interval,
                           m > 0 ? double(near) / double(m) : nan});
    cols += ",power_number,impeller_torque,impeller_in_contact,impeller_new_contacts,"
            "impeller_overlap_max_volume_fraction,impeller_overlap_max_over_radius,near_bottom_fraction";
    q.insert(q.end(),
             {Quantity::dimensionless, Quantity::torque, Quantity::dimensionless, Quantity::dimensionless,
              Quantity::dimensionless, Quantity::dimensionless, Quantity::dimensionless});
    out.append_series("tank", std::move(row), cols, q);
    if (!series_described) {
      out.set_attribute("/series/tank", "description",
                        "Derksen (2012) Figs. 3, 9, 14 and the power number, one row per sample: tN = t N "
                        "(revolutions); <z_p>/H and rms z_p'/H, solids-mass-weighted, of all spheres and "
                        "per kind (z_p = z + 1/2, the height above the floor); power_number = 2 pi N T/(rho "
                        "N^3 D^5) with T the torque on the impeller about its axis (opposing the rotation), "
                        "averaged over the steps since the previous row; impeller contacts: spheres "
                        "overlapping it now, first detections and the largest overlap (as a fraction of the "
                        "sphere's volume and of its radius) since the previous row; near_bottom_fraction: "
                        "spheres with z_p <= 1.01 a");
      series_described = true;
    }
    ++samples;
    if (initial)
      z_initial = zbar;
    if (zbar > z_max) {
      z_max = zbar;
      tn_at_max = tn(n);
    }
    z_last = zbar;
    rms_last = zrms;
    for (int k = 0; k < K; ++k)
      z_kind_last[std::size_t(k)] = mean[std::size_t(k)] / Hd;
    if (in_average(n)) {
      z_window_sum += zbar;
      for (int k = 0; k < K; ++k)
        z_window_sum_kind[std::size_t(k)] += mean[std::size_t(k)] / Hd;
      ++z_window_count;
    }
    torque_interval = 0;
    torque_interval_n = 0;
    contacts_interval = 0;
    overlap_interval = 0;
  }

  // Figs. 5, 10, 15: the solids volume of each sphere in each node layer in closed form
  // (sphere_slab_volume), not by point sampling, and the layer's solids velocity and rotation rate
  // weighted by that volume (the velocity of the solid phase in the slice).
  void sample_profile(Profile& p, const SystemState& s) {
    const auto& sp = s.spheres;
    for (std::size_t i = 0; i < sp.size(); ++i) {
      const double a = sp.radius[i], zc = height(s, i);
      const double u = sp.velocity[i].norm(), w = sp.angular_velocity[i].norm();
      const int k = kind_of(s, i);
      const int lo = std::max(0, int(std::floor(zc - a))), hi = std::min(H - 1, int(std::floor(zc + a)));
      for (int j = lo; j <= hi; ++j) {
        const double v = sphere_slab_volume(zc, a, double(j), double(j + 1));
        for (std::size_t r : {std::size_t(k), std::size_t(K)}) {
          const std::size_t idx = r * std::size_t(H) + std::size_t(j);
          p.volume[idx] += v;
          p.speed[idx] += v * u;
          p.spin[idx] += v * w;
        }
      }
    }
    ++p.samples;
    p.dirty = true;
  }

  // Which sphere (index), the impeller (-2) or liquid (-1) occupies each node of the plane normal
  // to axis `normal` at lattice coordinate `coord`; the plane's nodes are (u, v) = (x, z) for
  // normal y and (x, y) for normal z, idx = u + nu v. A node is solid if it lies inside a sphere:
  // each sphere's disc of radius sqrt(a^2 - d^2) is rasterised (spheres do not overlap; a node
  // shared by round-off goes to the lower index).
  void rasterise(const SystemState& s, int normal, double coord, bool with_impeller) {
    const int au = 0, av = normal == 1 ? 2 : 1;
    const int nu = L, nv = normal == 1 ? H : L;
    owner.assign(std::size_t(nu) * std::size_t(nv), -1);
    const auto& sp = s.spheres;
    for (std::size_t i = 0; i < sp.size(); ++i) {
      const auto& c = sp.position[i];
      const double d = c[normal] - coord, r2 = sp.radius[i] * sp.radius[i] - d * d;
      if (!(r2 > 0))
        continue;
      const double r = std::sqrt(r2), cu = c[au], cv = c[av];
      const int u0 = std::max(0, int(std::ceil(cu - r))), u1 = std::min(nu - 1, int(std::floor(cu + r)));
      const int v0 = std::max(0, int(std::ceil(cv - r))), v1 = std::min(nv - 1, int(std::floor(cv + r)));
      for (int v = v0; v <= v1; ++v)
        for (int u = u0; u <= u1; ++u) {
          const double du = u - cu, dv = v - cv;
          auto& o = owner[std::size_t(u) + std::size_t(nu) * std::size_t(v)];
          if (du * du + dv * dv < r2 && o == -1)
            o = int(i);
        }
    }
    if (!with_impeller)
      return;
    const std::size_t b = impeller;
    const ibm::Vec3 c{s.bodies.centre[0][b], s.bodies.centre[1][b], s.bodies.centre[2][b]};
    const ibm::Mat3& R = s.bodies.rotation[b];
#pragma omp parallel for schedule(static)
    for (int v = 0; v < nv; ++v)
      for (int u = 0; u < nu; ++u) {
        auto& o = owner[std::size_t(u) + std::size_t(nu) * std::size_t(v)];
        if (o != -1)
          continue;
        ibm::Vec3 x{0, 0, 0};
        x[std::size_t(au)] = u;
        x[std::size_t(av)] = v;
        x[std::size_t(normal)] = coord;
        if (shape.near_lab(x, c, R, 0.0) && shape.closest_lab(x, c, R).distance < 0.0)
          o = -2;
      }
  }

  // Figs. 6, 7 at a sample of the average window.
  void sample_planes(SystemState& s) {
    const auto& sp = s.spheres;
    // Vertical mid-plane: solids, and the liquid at the nodes that are neither in a sphere nor in
    // the impeller (so that the hub and shaft, never liquid, stay white in the plots as in Fig. 7).
    rasterise(s, 1, double(mid_row), true);
    auto& lat = *s.fluid;
    lat.compute_macroscopic(nullptr, lat.velocity(0), lat.velocity(1), lat.velocity(2), {0, mid_row, 0},
                            {L, mid_row + 1, H});
    const double *ux = lat.velocity(0), *uy = lat.velocity(1), *uz = lat.velocity(2);
    for (int z = 0; z < H; ++z)
      for (int x = 0; x < L; ++x) {
        const std::size_t p = std::size_t(x) + std::size_t(L) * std::size_t(z);
        const int o = owner[p];
        if (o >= 0) {
          ++mid_solid[p];
          mid_solid_speed[p] += sp.velocity[std::size_t(o)].norm();
        } else if (o == -1) {
          const std::size_t c = lat.index(x, mid_row, z);
          ++mid_liquid[p];
          mid_liquid_speed[p] += std::sqrt(ux[c] * ux[c] + uy[c] * uy[c] + uz[c] * uz[c]);
          mid_liquid_u[3 * p] += ux[c];
          mid_liquid_u[3 * p + 1] += uy[c];
          mid_liquid_u[3 * p + 2] += uz[c];
        }
      }
    // The horizontal plane z_p = a0 (Fig. 6 bottom), far below the impeller.
    rasterise(s, 2, bottom_z, false);
    for (std::size_t p = 0; p < owner.size(); ++p)
      bottom_solid[p] += owner[p] >= 0 ? 1 : 0;
    ++plane_samples;
    planes_dirty = true;
  }

  // Fig. 12 at a phase-locked step: solids fraction and vertical particle velocity in the
  // horizontal plane at the blades' lower edge.
  void sample_angle(const SystemState& s) {
    rasterise(s, 2, edge_z, false);
    for (std::size_t p = 0; p < owner.size(); ++p)
      if (owner[p] >= 0) {
        ++angle_solid[p];
        angle_uz[p] += s.spheres.velocity[std::size_t(owner[p])][2];
      }
    ++angle_samples;
    angle_dirty = true;
  }

  // Fig. 4: Re_slip = |u_p - u| 2a/nu with u the liquid velocity averaged over the nodes of a cube
  // of side 3a (and 4a) centred on the sphere that are in no sphere and not in the impeller (the
  // paper: "we only averaged the velocity in the part of the cube volumes not occupied by solid").
  // The paper finds some 20 % of the spheres at Re_p > 50 in the base case at tN = 21 and 50, for
  // both cubes (a resolution concern: a = 6 dx resolves Re_p up to about 50).
  void sample_slip(SystemState& s, Slip& sl) {
    update_velocity_field(s);
    const auto& lat = *s.fluid;
    const std::size_t cells = lat.cells();
    solid3d.assign(cells, 0);
    const auto& sp = s.spheres;
    const std::size_t m = sp.size();
    for (std::size_t i = 0; i < m; ++i) {
      const auto& c = sp.position[i];
      const double a = sp.radius[i];
      int lo[3], hi[3];
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::max(0, int(std::ceil(c[k] - a)));
        hi[k] = std::min(lat.size()[std::size_t(k)] - 1, int(std::floor(c[k] + a)));
      }
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int x = lo[0]; x <= hi[0]; ++x) {
            const double dx = x - c[0], dy = y - c[1], dz = z - c[2];
            if (dx * dx + dy * dy + dz * dz < a * a)
              solid3d[lat.index(x, y, z)] = 1;
          }
    }
    mark_impeller_3d(s);
    const double nu = s.viscosity();
    sl.re3.assign(m, nan);
    sl.re4.assign(m, nan);
    sl.type.assign(m, 0.0);
    const double *ux = lat.velocity(0), *uy = lat.velocity(1), *uz = lat.velocity(2);
    const auto n = lat.size();
#pragma omp parallel for schedule(dynamic, 16)
    for (std::ptrdiff_t ii = 0; ii < std::ptrdiff_t(m); ++ii) {
      const std::size_t i = std::size_t(ii);
      const auto& c = sp.position[i];
      const double a = sp.radius[i];
      for (int cube = 0; cube < 2; ++cube) {
        const double half = cube == 0 ? 1.5 * a : 2.0 * a;
        int lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::max(0, int(std::ceil(c[k] - half)));
          hi[k] = std::min(n[std::size_t(k)] - 1, int(std::floor(c[k] + half)));
        }
        double sum[3] = {0, 0, 0};
        long long count = 0;
        for (int z = lo[2]; z <= hi[2]; ++z)
          for (int y = lo[1]; y <= hi[1]; ++y)
            for (int x = lo[0]; x <= hi[0]; ++x) {
              const std::size_t idx = lat.index(x, y, z);
              if (solid3d[idx])
                continue;
              sum[0] += ux[idx];
              sum[1] += uy[idx];
              sum[2] += uz[idx];
              ++count;
            }
        double re = nan;
        if (count > 0) {
          const Eigen::Vector3d u(sum[0] / double(count), sum[1] / double(count), sum[2] / double(count));
          re = (sp.velocity[i] - u).norm() * 2.0 * a / nu;
        }
        (cube == 0 ? sl.re3 : sl.re4)[i] = re;
      }
      sl.type[i] = double(sp.type[i]);
    }
    solid3d.clear();
    solid3d.shrink_to_fit(); // one byte a cell, needed twice a run
    sl.done = true;
    write_slip(sl);
  }

  void mark_impeller_3d(const SystemState& s) {
    const auto& lat = *s.fluid;
    const auto n = lat.size();
    const std::size_t b = impeller;
    const ibm::Vec3 c{s.bodies.centre[0][b], s.bodies.centre[1][b], s.bodies.centre[2][b]};
    const ibm::Mat3& R = s.bodies.rotation[b];
    // The lab-frame bounding box of the body-frame box around rotor and shaft.
    const auto& p = g.impeller;
    const double r = std::max({p.tip_radius(), 0.5 * p.hub_diameter, 0.5 * p.shaft_diameter});
    const double zlo = -0.5 * std::max(p.hub_height, p.blade_projected_height()), zhi = p.shaft_top;
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (int corner = 0; corner < 8; ++corner) {
      const double xb[3] = {corner & 1 ? r : -r, corner & 2 ? r : -r, corner & 4 ? zhi : zlo};
      for (int k = 0; k < 3; ++k) {
        const double x = c[std::size_t(k)] + R[std::size_t(3 * k)] * xb[0] +
                         R[std::size_t(3 * k + 1)] * xb[1] + R[std::size_t(3 * k + 2)] * xb[2];
        lo[k] = std::min(lo[k], x);
        hi[k] = std::max(hi[k], x);
      }
    }
    int ilo[3], ihi[3];
    for (int k = 0; k < 3; ++k) {
      ilo[k] = std::max(0, int(std::floor(lo[k])) - 1);
      ihi[k] = std::min(n[std::size_t(k)] - 1, int(std::ceil(hi[k])) + 1);
    }
#pragma omp parallel for schedule(static)
    for (int z = ilo[2]; z <= ihi[2]; ++z)
      for (int y = ilo[1]; y <= ihi[1]; ++y)
        for (int x = ilo[0]; x <= ihi[0]; ++x) {
          const ibm::Vec3 xl{double(x), double(y), double(z)};
          if (shape.near_lab(xl, c, R, 0.0) && shape.closest_lab(xl, c, R).distance < 0.0)
            solid3d[lat.index(x, y, z)] = 1;
        }
  }

  // --- output -------------------------------------------------------------------------------

  static std::vector<double> as_double(const std::vector<std::int64_t>& v) {
    return std::vector<double>(v.begin(), v.end());
  }

  void write_geometry() {
    const std::size_t layers = std::size_t(H);
    std::vector<double> z(layers), open(layers);
    for (int k = 0; k < H; ++k) {
      z[std::size_t(k)] = (k + 0.5) / double(H);
      open[std::size_t(k)] = slab_volume[std::size_t(k)] / (double(L) * double(L));
    }
    out.replace_dataset("/tank/z_over_H", std::move(z), {std::size_t(H)}, Quantity::dimensionless,
                        "centre heights above the floor, over H, of the node layers the profiles use (layer "
                        "k spans z_p in [k, k+1])");
    out.replace_dataset("/tank/layer_open_fraction", std::move(open), {std::size_t(H)},
                        Quantity::dimensionless,
                        "per node layer, the share of its volume L^2 dz not taken by the impeller (the "
                        "profiles' solids fraction is over this liquid + solid volume)");
  }

  // A window's reach so far: its samples run to tN_sampled_to (now, or the window's end), and it is
  // complete once the run has passed its end (a short run's windows are partial).
  void set_reach(const std::string& base, long long now, long long last) {
    out.set_attribute(base, "tN_sampled_to", tn(std::min(now, last)));
    out.set_attribute(base, "complete", now >= last ? 1.0 : 0.0);
  }

  void write_profile(const Profile& p, long long now) {
    const std::string base = "/tank/profiles/" + p.name;
    const std::size_t n = std::size_t(K + 1) * std::size_t(H);
    std::vector<double> phi(n, nan), speed(n, nan), spin(n, nan);
    for (std::size_t r = 0; r <= std::size_t(K); ++r)
      for (std::size_t j = 0; j < std::size_t(H); ++j) {
        const std::size_t i = r * std::size_t(H) + j;
        phi[i] = p.volume[i] / (double(p.samples) * slab_volume[j]);
        if (p.volume[i] > 0) {
          speed[i] = p.speed[i] / p.volume[i] / g.tip_speed;
          spin[i] = p.spin[i] / p.volume[i] / g.angular_velocity;
        }
      }
    const std::vector<std::size_t> dims{std::size_t(K + 1), std::size_t(H)};
    const std::string rows = fmt::format("rows: kind 0 .. {}, then all spheres; columns: the node layers of "
                                         "/tank/z_over_H",
                                         K - 1);
    out.replace_dataset(base + "/solids_fraction", std::move(phi), dims, Quantity::dimensionless,
                        "Figs. 5, 10, 15: solids volume fraction of each horizontal node layer (exact "
                        "sphere-slab volumes over the layer's liquid + solid volume), averaged over the "
                        "window's samples; " +
                            rows);
    out.replace_dataset(base + "/speed_over_tip", std::move(speed), dims, Quantity::dimensionless,
                        "Fig. 5 centre: <|u_p|>/v_tip in each layer, weighted by each sphere's volume in it "
                        "(NaN: no solids there); " +
                            rows);
    out.replace_dataset(base + "/spin_over_omega", std::move(spin), dims, Quantity::dimensionless,
                        "Fig. 5 right: <|omega_p|>/Omega in each layer, weighted by each sphere's volume in "
                        "it (NaN: no solids there); " +
                            rows);
    out.set_attribute(base, "samples", double(p.samples));
    out.set_attribute(base, "tN_from", p.name == "initial" ? 0.0 : tn(p.first - 1));
    out.set_attribute(base, "tN_to", tn(p.last));
    set_reach(base, now, p.last);
  }

  void write_planes(long long now) {
    const std::string base = "/tank/planes";
    const std::size_t xz = mid_solid.size();
    const double ns = double(plane_samples);
    std::vector<double> solid(xz), liquid(xz), lspeed(xz, nan), lu(3 * xz, nan), sspeed(xz, nan);
    for (std::size_t p = 0; p < xz; ++p) {
      solid[p] = double(mid_solid[p]) / ns;
      liquid[p] = double(mid_liquid[p]) / ns;
      if (mid_liquid[p] > 0) {
        lspeed[p] = mid_liquid_speed[p] / double(mid_liquid[p]) / g.tip_speed;
        for (int k = 0; k < 3; ++k)
          lu[3 * p + std::size_t(k)] =
              mid_liquid_u[3 * p + std::size_t(k)] / double(mid_liquid[p]) / g.tip_speed;
      }
      if (mid_solid[p] > 0)
        sspeed[p] = mid_solid_speed[p] / double(mid_solid[p]) / g.tip_speed;
    }
    std::vector<double> bottom(bottom_solid.size());
    for (std::size_t p = 0; p < bottom.size(); ++p)
      bottom[p] = double(bottom_solid[p]) / ns;
    const std::vector<std::size_t> dxz{std::size_t(H), std::size_t(L)}, dxy{std::size_t(L), std::size_t(L)};
    const std::string mid = fmt::format("the vertical mid-plane, node row y = {} ([z][x] nodes)", mid_row);
    out.replace_dataset(base + "/mid_solids_fraction", std::move(solid), dxz, Quantity::dimensionless,
                        "Fig. 6 top: time-averaged solids volume fraction (share of samples a node lay in a "
                        "sphere) in " +
                            mid);
    out.replace_dataset(base + "/mid_liquid_fraction", std::move(liquid), dxz, Quantity::dimensionless,
                        "share of samples a node was liquid (in no sphere, not in the impeller) in " + mid +
                            "; 0: never liquid (white in Fig. 7)");
    out.replace_dataset(base + "/mid_liquid_speed_over_tip", std::move(lspeed), dxz, Quantity::dimensionless,
                        "Fig. 7 left: time average of |u|/v_tip over the samples a node was liquid (NaN: "
                        "never) in " +
                            mid);
    out.replace_dataset(base + "/mid_liquid_velocity_over_tip", std::move(lu),
                        {std::size_t(H), std::size_t(L), 3}, Quantity::dimensionless,
                        "time average of the liquid velocity u/v_tip (x, y, z) over the samples a node was "
                        "liquid (NaN: never) in " +
                            mid);
    out.replace_dataset(base + "/mid_solids_speed_over_tip", std::move(sspeed), dxz, Quantity::dimensionless,
                        "Fig. 7 right: time average of |u_p|/v_tip of the sphere a node lay in, over the "
                        "samples it was solid (NaN: never) in " +
                            mid);
    out.replace_dataset(base + "/bottom_solids_fraction", std::move(bottom), dxy, Quantity::dimensionless,
                        fmt::format("Fig. 6 bottom: time-averaged solids volume fraction in the horizontal "
                                    "plane z_p = a0 (lattice z = {:g}, [y][x] nodes)",
                                    bottom_z));
    out.set_attribute(base, "samples", double(plane_samples));
    out.set_attribute(base, "mid_plane_y", double(mid_row));
    out.set_attribute(base, "bottom_plane_z", bottom_z);
    out.set_attribute(base, "tN_from", cfg.average_window[0]);
    out.set_attribute(base, "tN_to", cfg.average_window[1]);
    set_reach(base, now, avg_last);
  }

  void write_angle() {
    const std::string base = "/tank/angle_resolved";
    const double ns = double(angle_samples);
    std::vector<double> phi(angle_solid.size()), uz(angle_solid.size(), nan);
    for (std::size_t p = 0; p < phi.size(); ++p) {
      phi[p] = double(angle_solid[p]) / ns;
      if (angle_solid[p] > 0)
        uz[p] = angle_uz[p] / double(angle_solid[p]) / g.tip_speed;
    }
    const std::vector<std::size_t> dxy{std::size_t(L), std::size_t(L)};
    const std::string where = fmt::format("the horizontal plane at the blades' lower edge (lattice z = {:g}, "
                                          "[y][x] nodes), at the steps the impeller stands at {:g} degrees "
                                          "(mod {:g}) in the average window",
                                          edge_z, cfg.angle_resolved_degrees, 360.0 / g.impeller.blade_count);
    out.replace_dataset(base + "/solids_fraction", std::move(phi), dxy, Quantity::dimensionless,
                        "Fig. 12 left: solids volume fraction in " + where);
    out.replace_dataset(base + "/particle_uz_over_tip", std::move(uz), dxy, Quantity::dimensionless,
                        "Fig. 12 right: vertical particle velocity u_p,z/v_tip of the sphere a node lay in, "
                        "averaged over the samples it was solid (NaN: never), in " +
                            where);
    out.set_attribute(base, "samples", double(angle_samples));
    out.set_attribute(base, "plane_z", edge_z);
    out.set_attribute(base, "angle_degrees", cfg.angle_resolved_degrees);
  }

  // Fig. 11; the still periods still open at the current step (when the window has not ended) are
  // counted as ending there (censored) in what is written, not in the state.
  void write_near_bottom(long long now) {
    const std::string base = "/tank/near_bottom";
    auto counts = still_counts, censored = still_censored;
    if (!still_closed && now >= avg_first)
      for (auto st : still_start)
        if (st >= 0)
          record_still(open_period(st, std::min(now, avg_last)), counts, censored);
    std::vector<double> sedges(std::size_t(speed_bins.count) + 2);
    sedges[0] = 0.0;
    const auto le = speed_bins.edges();
    std::copy(le.begin(), le.end(), sedges.begin() + 1);
    out.replace_dataset(base + "/speed_edges_over_tip", std::move(sedges),
                        {std::size_t(speed_bins.count) + 2}, Quantity::dimensionless,
                        "bin edges of |u_p|/v_tip: 0, then 10 a decade from 1e-5 to 1");
    out.replace_dataset(
        base + "/speed_counts", as_double(speed_counts), {speed_counts.size()}, Quantity::dimensionless,
        "Fig. 11 left: sphere-steps of spheres near the bottom (z_p <= 1.01 a) in the average "
        "window per |u_p|/v_tip bin (pdf = counts/(sum of counts + above)/bin width)");
    out.replace_dataset(base + "/still_time_edges_revolutions", still_bins.edges(),
                        {std::size_t(still_bins.count) + 1}, Quantity::dimensionless,
                        "bin edges of the still time tau N (revolutions), 10 a decade");
    out.replace_dataset(base + "/still_time_counts", as_double(counts), {counts.size()},
                        Quantity::dimensionless,
                        "Fig. 11 right: number of periods a sphere lay still (|u_p| <= 5e-3 v_tip) near the "
                        "bottom, per duration bin, within the average window; periods are clipped to the "
                        "window (one open at its end, or at the last step written, ends there)");
    out.replace_dataset(base + "/still_time_counts_censored", as_double(censored), {censored.size()},
                        Quantity::dimensionless,
                        "of still_time_counts, the periods clipped by the window's start or end (their "
                        "duration is a lower bound)");
    out.set_attribute(base, "speed_above", double(speed_above));
    out.set_attribute(base, "near_bottom_fraction",
                      sphere_steps > 0 ? double(near_steps) / double(sphere_steps) : nan);
    out.set_attribute(base, "steps", double(window_steps));
    out.set_attribute(base, "tN_from", cfg.average_window[0]);
    out.set_attribute(base, "tN_to", cfg.average_window[1]);
    set_reach(base, now, avg_last);
  }

  void write_slip(const Slip& sl) {
    const std::string base = "/tank/slip/tN_" + tn_name(sl.time);
    const std::size_t m = sl.re3.size();
    out.replace_dataset(
        base + "/reynolds_cube_3a", sl.re3, {m}, Quantity::dimensionless,
        "Fig. 4: per sphere Re_slip = |u_p - u| 2a/nu, u the liquid velocity averaged over the "
        "nodes of the cube of side 3a around the sphere that lie in no sphere and not in the "
        "impeller");
    out.replace_dataset(base + "/reynolds_cube_4a", sl.re4, {m}, Quantity::dimensionless,
                        "Fig. 4: as reynolds_cube_3a with a cube of side 4a");
    out.replace_dataset(base + "/type", sl.type, {m}, Quantity::dimensionless, "the kind of each sphere");
    out.set_attribute(base, "step", double(sl.step));
    out.set_attribute(base, "tN", tn(sl.step));
  }

  void write_dirty(long long now, bool all) {
    if (all)
      write_geometry();
    for (auto& p : profiles)
      if (p.samples > 0 && (p.dirty || all)) {
        write_profile(p, now);
        p.dirty = false;
      }
    if (plane_samples > 0 && (planes_dirty || all))
      write_planes(now);
    planes_dirty = false;
    if (angle_samples > 0 && (angle_dirty || all))
      write_angle();
    angle_dirty = false;
    if (window_steps > 0 && (near_dirty || all))
      write_near_bottom(now);
    near_dirty = false;
  }

  // --- checkpoint ---------------------------------------------------------------------------

  // Every accumulator, by name, for save and load alike (so that the two cannot disagree).
  template <class V>
  void visit(V&& v) {
    v.scalar("z_initial", z_initial);
    v.scalar("z_max", z_max);
    v.scalar("tn_at_max", tn_at_max);
    v.scalar("z_last", z_last);
    v.scalar("rms_last", rms_last);
    v.scalar("z_window_sum", z_window_sum);
    v.scalar("torque_interval", torque_interval);
    v.scalar("torque_window", torque_window);
    v.scalar("torque_run", torque_run);
    v.scalar("overlap_max", overlap_max);
    v.scalar("overlap_interval", overlap_interval);
    v.count("spheres", spheres);
    v.count("last_step", last_step);
    v.count("samples", samples);
    v.count("z_window_count", z_window_count);
    v.count("torque_interval_n", torque_interval_n);
    v.count("torque_window_n", torque_window_n);
    v.count("torque_run_n", torque_run_n);
    v.count("contacts", contacts);
    v.count("contacts_interval", contacts_interval);
    v.count("in_contact_last", in_contact_last);
    v.count("plane_samples", plane_samples);
    v.count("angle_samples", angle_samples);
    v.count("speed_above", speed_above);
    v.count("near_steps", near_steps);
    v.count("sphere_steps", sphere_steps);
    v.count("window_steps", window_steps);
    v.count("still_periods", still_periods);
    long long closed = still_closed ? 1 : 0;
    v.count("still_closed", closed);
    still_closed = closed != 0;
    v.doubles("z_kind_last", z_kind_last);
    v.doubles("z_window_sum_kind", z_window_sum_kind);
    for (std::size_t w = 0; w < profiles.size(); ++w) {
      auto& p = profiles[w];
      const std::string n = fmt::format("profile{}_", w);
      v.doubles(n + "volume", p.volume);
      v.doubles(n + "speed", p.speed);
      v.doubles(n + "spin", p.spin);
      v.count(n + "samples", p.samples);
    }
    v.ints("mid_solid", mid_solid);
    v.ints("mid_liquid", mid_liquid);
    v.ints("bottom_solid", bottom_solid);
    v.doubles("mid_liquid_speed", mid_liquid_speed);
    v.doubles("mid_liquid_u", mid_liquid_u);
    v.doubles("mid_solid_speed", mid_solid_speed);
    v.ints("angle_solid", angle_solid);
    v.doubles("angle_uz", angle_uz);
    v.ints("speed_counts", speed_counts);
    v.ints("still_counts", still_counts);
    v.ints("still_censored", still_censored);
    v.ints("still_start", still_start, true);
    for (std::size_t k = 0; k < slips.size(); ++k) {
      auto& sl = slips[k];
      const std::string n = fmt::format("slip{}_", k);
      long long done = sl.done ? 1 : 0;
      v.count(n + "done", done);
      sl.done = done != 0;
      v.doubles(n + "re3", sl.re3, true);
      v.doubles(n + "re4", sl.re4, true);
      v.doubles(n + "type", sl.type, true);
    }
  }
};

namespace {

struct Saver {
  CheckpointWriter& w;
  const std::string& prefix;
  std::vector<double> scalars;
  std::vector<std::int64_t> counts;
  void scalar(const char*, double& x) { scalars.push_back(x); }
  void count(const std::string&, long long& x) { counts.push_back(std::int64_t(x)); }
  void doubles(const std::string& n, std::vector<double>& v, bool = false) { w.write<double>(prefix + n, v); }
  void ints(const std::string& n, std::vector<std::int64_t>& v, bool = false) {
    w.write<std::int64_t>(prefix + n, v);
  }
};

struct Loader {
  const CheckpointReader& r;
  const std::string& prefix;
  std::vector<double> scalars;
  std::vector<std::int64_t> counts;
  std::size_t si = 0, ci = 0;
  void scalar(const char* n, double& x) {
    if (si >= scalars.size())
      throw InputError(fmt::format("tank diagnostics checkpoint: scalar '{}' missing", n));
    x = scalars[si++];
  }
  void count(const std::string& n, long long& x) {
    if (ci >= counts.size())
      throw InputError(fmt::format("tank diagnostics checkpoint: count '{}' missing", n));
    x = counts[ci++];
  }
  template <class T>
  void read(const std::string& n, std::vector<T>& v, bool any_size) {
    auto got = r.read<T>(prefix + n);
    if (!any_size && got.size() != v.size())
      throw InputError(fmt::format("tank diagnostics checkpoint: '{}' has {} values, this tank needs {}", n,
                                   got.size(), v.size()));
    v = std::move(got);
  }
  void doubles(const std::string& n, std::vector<double>& v, bool any_size = false) { read(n, v, any_size); }
  void ints(const std::string& n, std::vector<std::int64_t>& v, bool any_size = false) {
    read(n, v, any_size);
  }
};

} // namespace

TankDiagnostics::TankDiagnostics(RunOutput& out, const TankGeometry& geometry,
                                 const TankDiagnosticsConfig& cfg, std::size_t impeller_body)
    : impl_(std::make_unique<Impl>(out, geometry, cfg, impeller_body)) {}

TankDiagnostics::~TankDiagnostics() = default;

ObserverAction TankDiagnostics::on_step(SystemState& s, const StepReport& r, const StepPhase& p) {
  auto& d = *impl_;
  const long long n = p.step;
  if (impl_->impeller >= s.body_count())
    throw InputError(fmt::format("tank diagnostics: impeller body {} does not exist ({} bodies)", d.impeller,
                                 s.body_count()));
  d.spheres = (long long)s.spheres.size();
  d.last_step = n;
  bool commit = false;
  // The loads exist once a step has run (the body-loads stage sizes them).
  if (!p.initial && s.loads.torque[2].size() > d.impeller) {
    const double t = d.axis_torque(s);
    d.torque_interval += t;
    ++d.torque_interval_n;
    d.torque_run += t;
    ++d.torque_run_n;
    if (d.in_average(n)) {
      d.torque_window += t;
      ++d.torque_window_n;
    }
  }
  if (!p.initial) {
    d.contacts += (long long)r.contact.new_contacts;
    d.contacts_interval += (long long)r.contact.new_contacts;
    d.in_contact_last = (long long)r.contact.in_contact;
    d.overlap_max = std::max(d.overlap_max, r.contact.max_overlap_over_radius);
    d.overlap_interval = std::max(d.overlap_interval, r.contact.max_overlap_over_radius);
  }
  d.track_still(s, n);
  if (p.initial || n % d.interval == 0) {
    d.sample_series(s, n, p.initial);
    if (p.initial)
      d.sample_profile(d.profiles[0], s);
    else
      for (std::size_t w = 1; w < d.profiles.size(); ++w)
        if (n >= d.profiles[w].first && n <= d.profiles[w].last)
          d.sample_profile(d.profiles[w], s);
    if (!p.initial && d.in_average(n))
      d.sample_planes(s);
    if (p.initial)
      d.write_geometry();
    commit = true;
  }
  if (!p.initial && d.in_average(n) &&
      at_impeller_position(n, d.spr, d.cfg.angle_resolved_degrees, d.g.impeller.blade_count,
                           d.blade0_initial_degrees(s)))
    d.sample_angle(s);
  for (auto& sl : d.slips)
    if (!sl.done && n == sl.step && (n > 0 || p.initial)) {
      d.sample_slip(s, sl);
      commit = true;
    }
  if (commit) {
    d.write_dirty(n, false);
    d.out.commit();
  }
  return ObserverAction::Continue;
}

void TankDiagnostics::on_finish(SystemState&, const StepPhase& p) {
  auto& d = *impl_;
  d.write_dirty(std::max(p.step, d.last_step), true);
  d.out.commit();
}

void TankDiagnostics::save(CheckpointWriter& w, const std::string& prefix) const {
  Saver sv{w, prefix, {}, {}};
  impl_->visit(sv);
  w.write<double>(prefix + "scalars", sv.scalars);
  w.write<std::int64_t>(prefix + "counts", sv.counts);
}

void TankDiagnostics::load(const CheckpointReader& r, const std::string& prefix) {
  Loader ld{r, prefix, r.read<double>(prefix + "scalars"), r.read<std::int64_t>(prefix + "counts")};
  impl_->visit(ld);
  for (auto& p : impl_->profiles)
    p.dirty = false;
}

long long TankDiagnostics::series_samples() const {
  return impl_->samples;
}
long long TankDiagnostics::average_window_samples() const {
  return impl_->plane_samples;
}
long long TankDiagnostics::angle_resolved_samples() const {
  return impl_->angle_samples;
}

void TankDiagnostics::add_figures(FlatJson& json) const {
  const auto& d = *impl_;
  json.set("spheres", d.spheres);
  json.set("revolutions", d.last_step >= 0 ? d.tn(d.last_step) : 0.0);
  json.set("z_mean_over_H_initial", d.z_initial);
  json.set("z_mean_over_H_max", d.samples > 0 && d.spheres > 0 ? d.z_max : nan); // no spheres: none
  json.set("tN_at_z_mean_max", d.tn_at_max);
  json.set("z_mean_over_H_last", d.z_last);
  json.set("z_rms_over_H_last", d.rms_last);
  json.set("z_mean_over_H_window_mean",
           d.z_window_count > 0 ? d.z_window_sum / double(d.z_window_count) : nan);
  for (int k = 0; k < d.K && d.K > 1; ++k) {
    json.set(fmt::format("z_mean_over_H_last_kind{}", k), d.z_kind_last[std::size_t(k)]);
    json.set(fmt::format("z_mean_over_H_window_mean_kind{}", k),
             d.z_window_count > 0 ? d.z_window_sum_kind[std::size_t(k)] / double(d.z_window_count) : nan);
  }
  // The power number over the part of the average window the run covered, else over the whole run.
  const bool window = d.torque_window_n > 0;
  const double torque = window               ? d.torque_window / double(d.torque_window_n)
                        : d.torque_run_n > 0 ? d.torque_run / double(d.torque_run_n)
                                             : nan;
  json.set("power_number_mean", d.power_number(torque));
  json.set("power_number_from_tN", window ? d.tn(d.avg_first - 1) : 0.0);
  json.set("power_number_to_tN",
           window ? d.tn(std::min(d.last_step, d.avg_last)) : d.tn(std::max(d.last_step, 0LL)));
  json.set("impeller_overlap_max", cap_volume_fraction(d.overlap_max));
  json.set("impeller_overlap_max_over_radius", d.overlap_max);
  json.set("impeller_contacts", d.contacts);
  json.set("average_window_samples", d.plane_samples);
  json.set("angle_resolved_samples", d.angle_samples);
  json.set("near_bottom_fraction_mean",
           d.sphere_steps > 0 ? double(d.near_steps) / double(d.sphere_steps) : nan);
  json.set("still_periods", d.still_periods);
  for (const auto& sl : d.slips) {
    if (!sl.done)
      continue;
    for (int cube = 0; cube < 2; ++cube) {
      const auto& re = cube == 0 ? sl.re3 : sl.re4;
      std::vector<double> v;
      for (double x : re)
        if (std::isfinite(x))
          v.push_back(x);
      const std::string key = fmt::format("tN_{}_cube_{}a", tn_name(sl.time), cube == 0 ? 3 : 4);
      double above = nan, median = nan;
      if (!v.empty()) {
        std::sort(v.begin(), v.end());
        median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
        above =
            double(std::count_if(v.begin(), v.end(), [](double x) { return x > 50.0; })) / double(v.size());
      }
      json.set("slip_re_median_" + key, median);
      json.set("slip_re_above_50_fraction_" + key, above);
    }
  }
}

} // namespace lbmix::coupling
