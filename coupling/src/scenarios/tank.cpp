#include "coupling/scenarios/tank.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/config.hpp"
#include "coupling/io/output.hpp"
#include "coupling/run/output_observer.hpp"
#include "coupling/scenarios/box.hpp"
#include "coupling/scenarios/radius_calibration.hpp"
#include "coupling/scenarios/tank_diagnostics.hpp"
#include "coupling/step/stages.hpp"

#include "ibm/sphere_surface.hpp"
#include "particles/bed_generator.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <numbers>

namespace lbmix::coupling {

namespace {

constexpr double kPi = std::numbers::pi;
// The largest impeller tip speed accepted (lattice units): LB's compressibility error grows with
// Ma^2 = 3 u^2; the paper's base case runs at 0.126 (Ma 0.22); 0.2 is Ma 0.35.
constexpr double kMaxTipSpeed = 0.2;
// Random close packing: no bed of hard spheres is denser; the poured bed of the bed generator
// settles near 0.6 (particles/bed_generator.hpp: 0.599 for the base case).
constexpr double kClosePacking = 0.64;
constexpr double kBedPacking = 0.6;

double sphere_volume(double a) {
  return 4.0 / 3.0 * kPi * a * a * a;
}

// What the demo keeps of the paper's base case and what it breaks (printed at its start).
constexpr const char* kDemoSimilarity =
    "demo: keeps theta = 24, rho_s/rho = 2.5, phi = 0.083, H/L, D/L, V_i/L^3 and nu = 0.003; breaks Re "
    "(410 instead of 1920), D/a0 (9.6 instead of 24: spheres 2.5 times larger against the impeller), M "
    "(228 instead of 3600), the resolution (a0 = 4 instead of 6) and the run length (12 revolutions; the "
    "paper's averages are over tN = 20-50)";

// The paper's presets ("Flow System", Table 1, "Shields number effects", "Bidisperse systems").
TankConfig preset(const std::string& name) {
  TankConfig c;
  c.preset = name;
  c.run.output_interval = 0; // set from the steps per revolution below (read_tank)
  if (name == "base")
    return c;
  if (name == "theta6" || name == "theta12" || name == "theta48" || name == "theta96") {
    c.shields = std::stod(name.substr(5)); // theta varied through g (the paper)
    return c;
  }
  if (name == "bidensity") {
    // Half the spheres each, rho_s/rho = 2.0 and 3.0 (mean 2.5): mass shares 2/5 and 3/5; theta
    // = 24 on the mean solids density.
    c.kinds = {TankKind{1.0, 2.0, 0.4, 0.0}, TankKind{1.0, 3.0, 0.6, 0.0}};
    return c;
  }
  if (name == "bisize") {
    // Half the solids volume (and mass) each in a0 = 6 and a1 = 7 (the paper's a1 = 1.17 a0 with
    // a = 6 and 7 lattice spacings): 1800 + 1134 spheres keep phi = 0.083.
    c.kinds = {TankKind{1.0, 2.5, 0.5, 0.0}, TankKind{7.0 / 6.0, 2.5, 0.5, 0.0}};
    c.spheres = 2934;
    return c;
  }
  if (name == "demo") {
    // A reduced tank that runs end to end in under 15 minutes on 2 cores (kDemoSimilarity).
    c.radius = 4;
    c.impeller_over_radius = 9.6; // D = 38.4, L = 96, H = 80
    c.reynolds = 409.6;           // with nu = 0.003: 1200 steps per revolution, tip speed 0.10
    c.spheres = 228;
    c.revolutions = 12;
    c.diagnostics.profile_windows = {{0, 1}, {2, 3}, {5, 6}, {11, 12}};
    c.diagnostics.average_window = {6, 12};
    c.diagnostics.slip_times = {6, 12};
    return c;
  }
  std::string list;
  for (const auto& p : tank_presets())
    list += (list.empty() ? "" : ", ") + p;
  throw InputError(fmt::format("tank: unknown preset '{}'; accepted: {} (or a case file)", name, list));
}

std::vector<std::array<double, 2>> windows(const std::vector<double>& flat) {
  std::vector<std::array<double, 2>> w;
  for (std::size_t i = 0; i + 1 < flat.size(); i += 2)
    w.push_back({flat[i], flat[i + 1]});
  return w;
}

std::vector<double> flat(const std::vector<std::array<double, 2>>& w) {
  std::vector<double> f;
  for (const auto& x : w)
    f.insert(f.end(), {x[0], x[1]});
  return f;
}

void read_tank_keys(ConfigReader& r, TankConfig& c) {
  const TankConfig d = c; // the preset's values are the defaults
  c.reynolds = r.get_double("tank.reynolds", d.reynolds, 1e-3, 1e6, "N D^2/nu");
  c.spheres = r.get_int("tank.spheres", d.spheres, 0, 10'000'000, "M");
  c.shields =
      r.get_double("tank.shields", d.shields, 1e-6, 1e6, "theta = rho N^2 D^2/(g (rho_s - rho) 2 a0); > 0");
  c.impeller_over_radius =
      r.get_double("tank.impeller_over_radius", d.impeller_over_radius, 1.0, 1e4, "D/a0");
  c.height_over_width = r.get_double("tank.height_over_width", d.height_over_width, 0.1, 10.0, "H/L");
  c.impeller_over_width =
      r.get_double("tank.impeller_over_width", d.impeller_over_width, 0.0, 10.0, "D/L; accepted (0, 0.8]");
  c.impeller_volume_over_width3 =
      r.get_double("tank.impeller_volume_over_width3", d.impeller_volume_over_width3, 1e-6, 0.1,
                   "V_i/L^3 (impeller plus shaft)");
  c.radius = r.get_double("tank.radius", d.radius, 2.0, 64.0, "a0 in lattice spacings");
  const bool has_nu = r.has("tank.nu"), has_spr = r.has("tank.steps_per_revolution");
  c.nu = has_nu || !has_spr ? std::optional(r.get_double("tank.nu", d.nu.value_or(0.003), 0.0, max_nu,
                                                         "lattice units (tau = 3 nu + 1/2 <= 30)"))
                            : std::nullopt;
  c.steps_per_revolution =
      has_spr ? std::optional(r.get_double("tank.steps_per_revolution", d.steps_per_revolution.value_or(3600),
                                           10.0, 1e9, "time steps"))
              : d.steps_per_revolution;
  c.revolutions = r.get_double("tank.revolutions", d.revolutions, 0.0, 1e6, "impeller revolutions");
  c.bed_seed = std::uint64_t(r.get_int("tank.bed_seed", std::int64_t(d.bed_seed), 0, 1LL << 62));
  const std::size_t nk = r.table_count("tank.kinds");
  if (nk > 0) {
    c.kinds.assign(nk, TankKind{});
    for (std::size_t k = 0; k < nk; ++k) {
      auto key = [&](const char* x) { return ConfigReader::element("tank.kinds", k, x); };
      c.kinds[k].radius_over_a0 = r.get_double(key("radius_over_a0"), 1.0, 0.1, 10.0, "a_k/a0");
      c.kinds[k].density_ratio = r.get_double(key("density_ratio"), 2.5, 1.0, 1e3, "rho_s/rho, > 1");
      c.kinds[k].mass_share =
          r.get_double(key("mass_share"), 1.0 / double(nk), 0.0, 1.0, "share of the solids mass");
      c.kinds[k].input_radius =
          r.get_double(key("input_radius"), 0.0, 0.0, 1000, "lattice spacings (0: calibrated)");
    }
    if (nk > 2)
      r.add_error("tank.kinds", fmt::format("tank.kinds has {} kinds; accepted: 1 or 2", nk));
    // The shares of the solids mass sum to 1 (reference.toml); 0.9 + 0.3 ran silently as 0.75 + 0.25.
    double sum = 0;
    for (const auto& k : c.kinds)
      sum += k.mass_share;
    if (!(std::abs(sum - 1.0) <= 1e-6))
      r.add_error("tank.kinds",
                  fmt::format("tank.kinds: the mass_share values sum to {}; accepted: shares in [0, 1] that "
                              "sum to 1 (a kind's share of the solids mass)",
                              sum));
  }
  c.example_particle_diameter_m =
      r.get_double("tank.example.particle_diameter_m", d.example_particle_diameter_m, 1e-9, 1.0, "m");
  c.example_gravity_m_s2 =
      r.get_double("tank.example.gravity_m_s2", d.example_gravity_m_s2, 1e-6, 1e4, "m/s^2");
  c.example_liquid_density_kg_m3 =
      r.get_double("tank.example.liquid_density_kg_m3", d.example_liquid_density_kg_m3, 1.0, 1e5, "kg/m^3");
  auto& g = c.diagnostics;
  g.interval_revolutions = r.get_double("diagnostics.interval_revolutions",
                                        d.diagnostics.interval_revolutions, 1e-4, 10.0, "revolutions");
  g.profile_windows =
      windows(r.get_double_list("diagnostics.profile_windows", flat(d.diagnostics.profile_windows), 0.0, 1e6,
                                2, "revolutions, [start, end] pairs written flat"));
  for (const auto& w : g.profile_windows)
    if (!(w[0] < w[1])) {
      r.add_error(
          "diagnostics.profile_windows",
          fmt::format("diagnostics.profile_windows has [{}, {}], which ends before it starts; accepted: "
                      "[start, end] pairs with start < end (revolutions)",
                      w[0], w[1]));
      break;
    }
  const auto aw =
      r.get_double_list("diagnostics.average_window",
                        std::vector<double>{d.diagnostics.average_window[0], d.diagnostics.average_window[1]},
                        0.0, 1e6, 2, "revolutions [start, end]");
  if (aw.size() == 2 && !(aw[0] < aw[1]))
    r.add_error(
        "diagnostics.average_window",
        fmt::format("diagnostics.average_window = [{}, {}] ends before it starts; accepted: [start, end] "
                    "with start < end (revolutions)",
                    aw[0], aw[1]));
  else if (aw.size() == 2)
    g.average_window = {aw[0], aw[1]};
  else
    r.add_error("diagnostics.average_window",
                "diagnostics.average_window needs exactly [start, end] (revolutions)");
  g.slip_times =
      r.get_double_list("diagnostics.slip_times", d.diagnostics.slip_times, 0.0, 1e6, 1, "revolutions");
  g.near_bottom_over_a0 =
      r.get_double("diagnostics.near_bottom_over_a0", d.diagnostics.near_bottom_over_a0, 1.0, 10.0, "z_p/a0");
  g.still_speed_over_tip = r.get_double("diagnostics.still_speed_over_tip",
                                        d.diagnostics.still_speed_over_tip, 0.0, 1.0, "|u_p|/v_tip");
  g.angle_resolved_degrees = r.get_double("diagnostics.angle_resolved_degrees",
                                          d.diagnostics.angle_resolved_degrees, 0.0, 90.0, "degrees");
}

// Terminal settling velocity of a sphere with the Schiller-Naumann drag (the paper's Re_p_inf):
// (rho_s - rho)(4/3) pi a^3 g = (1/2) rho U^2 pi a^2 C_D, C_D = (24/Re)(1 + 0.15 Re^0.687).
double schiller_naumann_terminal_velocity(double a, double density_ratio, double g, double nu) {
  auto excess = [&](double U) {
    const double re = 2.0 * a * U / nu;
    const double cd = 24.0 / re * (1.0 + 0.15 * std::pow(re, 0.687));
    return 0.5 * U * U * kPi * a * a * cd - (density_ratio - 1.0) * sphere_volume(a) * g;
  };
  double lo = 1e-12, hi = 10.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = std::sqrt(lo * hi);
    (excess(mid) > 0 ? hi : lo) = mid;
  }
  return std::sqrt(lo * hi);
}

} // namespace

void print_tank_setup(std::ostream& os, const TankConfig& c, const TankGeometry& g) {
  if (c.source == "preset " + c.preset)
    os << fmt::format("lbmix tank: preset {}\n", c.preset);
  else
    os << fmt::format("lbmix tank: {} (preset {})\n", c.source, c.preset);
  if (c.preset == "demo") {
    // The note holds for the preset's groups; with any of them overridden it would not.
    const TankConfig d = preset("demo");
    auto same_kinds = [&] {
      if (c.kinds.size() != d.kinds.size())
        return false;
      for (std::size_t k = 0; k < c.kinds.size(); ++k)
        if (c.kinds[k].radius_over_a0 != d.kinds[k].radius_over_a0 ||
            c.kinds[k].density_ratio != d.kinds[k].density_ratio ||
            c.kinds[k].mass_share != d.kinds[k].mass_share)
          return false;
      return true;
    };
    const bool as_preset =
        c.reynolds == d.reynolds && c.spheres == d.spheres && c.shields == d.shields &&
        c.impeller_over_radius == d.impeller_over_radius && c.height_over_width == d.height_over_width &&
        c.impeller_over_width == d.impeller_over_width &&
        c.impeller_volume_over_width3 == d.impeller_volume_over_width3 && c.radius == d.radius &&
        c.nu == d.nu && c.steps_per_revolution == d.steps_per_revolution && c.revolutions == d.revolutions &&
        same_kinds();
    if (as_preset)
      os << "  " << kDemoSimilarity << "\n";
    else
      os << "  demo with overridden groups (the values below); what it keeps of the base case is not the "
            "preset's\n";
  }
  TankGroups groups;
  groups.reynolds = c.reynolds;
  groups.shields = c.shields;
  groups.impeller_over_radius = c.impeller_over_radius;
  groups.density_ratio = g.mean_density_ratio;
  groups.height_over_width = double(g.height) / g.width;
  groups.impeller_over_width = g.impeller_diameter / g.width;
  groups.solids_fraction = g.solids_fraction;
  groups.radius_cells = g.a0;
  groups.nu_lattice = g.nu;
  TankLattice t;
  t.width = g.width;
  t.height = g.height;
  t.impeller_diameter = g.impeller_diameter;
  t.radius = g.a0;
  t.nu = g.nu;
  t.tau = g.tau;
  t.steps_per_revolution = g.steps_per_revolution;
  t.revolutions_per_step = g.revolutions_per_step;
  t.angular_velocity = g.angular_velocity;
  t.tip_speed = g.tip_speed;
  t.gravity = g.gravity;
  t.density_ratio = g.mean_density_ratio;
  t.impeller_volume = g.impeller_volume;
  t.n_spheres = c.spheres;
  t.solids_fraction = g.solids_fraction;
  const Units u =
      tank_units(t, c.example_particle_diameter_m, c.example_gravity_m_s2, c.example_liquid_density_kg_m3);
  os << fmt::format(
      "  the physical example of these groups ({} mm spheres, g = {} m/s^2, rho = {} kg/m^3):\n",
      1e3 * c.example_particle_diameter_m, c.example_gravity_m_s2, c.example_liquid_density_kg_m3);
  tank_table(groups, t, u).print(os);
  os << fmt::format(
      "  tank {} x {} x {} nodes (L = {}, H = {}), impeller D = {:.4g}, hub {:.4g} x {:.4g}, shaft "
      "{:.4g}, blades {:.4g} x {:.4g}, V_i/L^3 = {:.5f}\n",
      g.width, g.width, g.height, g.width, g.height, g.impeller_diameter, g.impeller.hub_diameter,
      g.impeller.hub_height, g.impeller.shaft_diameter, g.impeller.blade_width, g.impeller.blade_thickness,
      g.impeller_volume / std::pow(double(g.width), 3));
  for (std::size_t k = 0; k < g.spheres_per_kind.size(); ++k)
    os << fmt::format("  kind {}: {} spheres, a = {:.4g}, rho_s/rho = {}\n", k, g.spheres_per_kind[k],
                      g.radius_per_kind[k], g.density_per_kind[k]);
  os << fmt::format(
      "  N = {:.6g} rev/step ({:.6g} steps/rev), tip speed {:.4g} (Ma {:.3f}), g = {:.4e}, tau = {:.5f}\n",
      g.revolutions_per_step, g.steps_per_revolution, g.tip_speed, g.tip_speed / lattice_sound_speed,
      g.gravity, g.tau);
  os << fmt::format(
      "  phi = {:.4f}, bed about {:.3g} a0 thick; Re_p_inf = {:.3g} (Schiller-Naumann; paper ~25); "
      "Ar = {:.4g}; Zwietering (s = 6): theta_js = {:.3g} (paper ~83), N_js/N = {:.3g}\n",
      g.solids_fraction, g.bed_height_estimate / g.a0, g.settling_reynolds, g.archimedes,
      g.zwietering_shields, g.zwietering_speed_ratio);
}

namespace {} // namespace

std::vector<std::string> tank_presets() {
  return {"base", "theta6", "theta12", "theta48", "theta96", "bidensity", "bisize", "demo"};
}

TankConfig read_tank(const std::string& arg, const std::vector<std::string>& overrides) {
  const auto presets = tank_presets();
  const bool is_preset = std::find(presets.begin(), presets.end(), arg) != presets.end();
  std::optional<ConfigReader> reader;
  if (is_preset)
    reader.emplace(ConfigReader::from_string("", "preset " + arg));
  else {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(arg, ec) && arg.find('.') == std::string::npos) {
      (void)preset(arg); // throws: an unknown preset, naming the accepted ones
    }
    reader.emplace(ConfigReader::from_file(arg));
  }
  auto& r = *reader;
  for (const auto& o : overrides)
    r.set_override(o);
  const std::string name = r.get_choice("tank.preset", is_preset ? arg : std::string("base"), presets);
  TankConfig c = preset(name);
  c.source = is_preset ? "preset " + arg : arg;
  read_tank_keys(r, c);
  read_collision_section(r, c.suspension.lattice.collision);
  read_prefetch_key(r, c.suspension.lattice);
  read_ibm_section(r, c.suspension);
  read_particle_section(r, c.suspension, false);
  // [run]: the output defaults of a tank, a tenth of a revolution apart (set once the steps per
  // revolution are known; a key given in the file wins).
  const double spr = c.steps_per_revolution ? *c.steps_per_revolution
                                            : c.impeller_over_radius * c.radius * c.impeller_over_radius *
                                                  c.radius / (c.reynolds * c.nu.value_or(0.003));
  RunControl def;
  def.output_interval = std::max<long long>(1, std::llround(spr / 10));
  def.slice_interval = def.output_interval;
  def.field_interval = 0;
  def.sphere_series_max = 0;
  def.steps = std::llround(c.revolutions * spr);
  // tank.revolutions set on the command line (lbmix tank --revolutions R) sets the run's length
  // also where the case file gives run.steps (a resumed run's config.toml does): run.steps then
  // follows it, as an override, so that the resolved case (config.toml, run.h5) holds it.
  if (r.overridden("tank.revolutions") && !r.overridden("run.steps") && std::isfinite(c.revolutions) &&
      c.revolutions > 0 && c.revolutions * spr < 9e18)
    r.set_override(fmt::format("run.steps={}", def.steps));
  const int width =
      int(std::lround(c.impeller_over_radius * c.radius / std::max(1e-9, c.impeller_over_width)));
  const int height = int(std::lround(c.height_over_width * width));
  read_run_section(r, c.run, {std::max(width, 1), std::max(width, 1), std::max(height, 1)}, def);
  r.finish();
  c.resolved_toml = r.resolved_toml();
  if (!r.has("run.steps"))
    c.run.steps = std::llround(c.revolutions * spr);
  return c;
}

TankGeometry tank_geometry(const TankConfig& c) {
  TankGeometry g;
  if (!(c.impeller_over_width > 0.0 && c.impeller_over_width <= 0.8))
    throw InputError(
        fmt::format("tank.impeller_over_width = {}: the impeller (tip radius 0.51 D) must fit the tank "
                    "(D >= L is impossible); accepted: D/L in (0, 0.8]",
                    c.impeller_over_width));
  if (!(c.shields > 0.0))
    throw InputError(fmt::format("tank.shields = {}; accepted: theta > 0", c.shields));
  if (c.kinds.empty() || c.kinds.size() > 2)
    throw InputError(fmt::format("tank.kinds: {} kinds; accepted: 1 or 2", c.kinds.size()));
  g.a0 = c.radius;
  g.impeller_diameter = c.impeller_over_radius * c.radius;
  g.width = int(std::lround(g.impeller_diameter / c.impeller_over_width));
  g.height = int(std::lround(c.height_over_width * g.width));
  if (g.width < 16 || g.height < 16)
    throw InputError(
        fmt::format("the tank is {} x {} x {} nodes; accepted: at least 16 each (raise tank.radius or "
                    "tank.impeller_over_radius)",
                    g.width, g.width, g.height));
  const double d2 = g.impeller_diameter * g.impeller_diameter;
  // Re = N D^2/nu ties nu and the steps per revolution.
  if (c.nu && c.steps_per_revolution) {
    const double spr = d2 / (c.reynolds * *c.nu);
    if (std::abs(spr - *c.steps_per_revolution) > 1e-6 * spr)
      throw InputError(
          fmt::format("tank.steps_per_revolution = {} and tank.nu = {} disagree with tank.reynolds = {} "
                      "(Re = N D^2/nu with D = {} needs {} steps per revolution); give one of them",
                      *c.steps_per_revolution, *c.nu, c.reynolds, g.impeller_diameter, spr));
  }
  g.nu = c.nu ? *c.nu : d2 / (c.reynolds * *c.steps_per_revolution);
  g.steps_per_revolution = c.steps_per_revolution ? *c.steps_per_revolution : d2 / (c.reynolds * g.nu);
  g.tau = 3.0 * g.nu + 0.5;
  if (!(g.tau > 0.5 && g.tau <= max_tau))
    throw InputError(fmt::format("tank.nu = {} gives tau = {}, outside (0.5, 30]; accepted: nu in (0, {}]",
                                 g.nu, g.tau, max_nu));
  g.revolutions_per_step = 1.0 / g.steps_per_revolution;
  g.angular_velocity = 2.0 * kPi * g.revolutions_per_step;
  g.tip_speed = kPi * g.revolutions_per_step * g.impeller_diameter;
  if (g.tip_speed > kMaxTipSpeed)
    throw InputError(fmt::format(
        "the impeller tip speed pi N D = {:.4g} (lattice Mach number {:.3g}) exceeds {}; "
        "accepted: at most {}: raise tank.steps_per_revolution (now {:.6g}) or lower "
        "tank.reynolds / raise tank.nu",
        g.tip_speed, g.tip_speed / lattice_sound_speed, kMaxTipSpeed, kMaxTipSpeed, g.steps_per_revolution));

  // The impeller: a standard PBT sized to V_i (ibm/pitched_blade_turbine.hpp), its middle at H/2,
  // the shaft to the lid.
  const double L = g.width, H = g.height;
  g.impeller_centre = {0.5 * (L - 1), 0.5 * (L - 1), 0.5 * (H - 1)};
  const double shaft_top = H - 0.5 - g.impeller_centre[2];
  try {
    g.impeller = ibm::with_shaft_for_volume(
        ibm::standard_pitched_blade_turbine(g.impeller_diameter, 0.1 * g.impeller_diameter, shaft_top),
        c.impeller_volume_over_width3 * L * L * L);
    g.impeller.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(
        fmt::format("tank.impeller_volume_over_width3 = {}: no pitched-blade turbine of D = {} has that "
                    "volume ({})",
                    c.impeller_volume_over_width3, g.impeller_diameter, e.what()));
  }
  g.impeller_volume = ibm::pitched_blade_turbine_volume(g.impeller);

  // Spheres per kind from the mass shares: n_k ~ share_k / (rho_k a_k^3), summing to M.
  double share_sum = 0;
  for (const auto& k : c.kinds)
    share_sum += k.mass_share;
  if (!(share_sum > 0))
    throw InputError("tank.kinds: the mass shares sum to 0; accepted: positive shares");
  std::vector<double> weight;
  double wsum = 0;
  for (const auto& k : c.kinds) {
    if (!(k.density_ratio > 1.0))
      throw InputError(
          fmt::format("tank.kinds: density_ratio = {}; accepted: > 1 (heavier than the liquid: theta "
                      "needs rho_s > rho)",
                      k.density_ratio));
    const double a = k.radius_over_a0 * g.a0;
    weight.push_back(k.mass_share / share_sum / (k.density_ratio * a * a * a));
    wsum += weight.back();
    g.radius_per_kind.push_back(a);
    g.density_per_kind.push_back(k.density_ratio);
  }
  long long assigned = 0;
  for (std::size_t k = 0; k < c.kinds.size(); ++k) {
    const long long n =
        k + 1 == c.kinds.size() ? c.spheres - assigned : std::llround(double(c.spheres) * weight[k] / wsum);
    g.spheres_per_kind.push_back(n);
    assigned += n;
  }
  double rho_vol = 0;
  for (std::size_t k = 0; k < c.kinds.size(); ++k) {
    const double v = double(g.spheres_per_kind[k]) * sphere_volume(g.radius_per_kind[k]);
    g.solids_volume += v;
    rho_vol += v * g.density_per_kind[k];
  }
  g.mean_density_ratio = g.solids_volume > 0 ? rho_vol / g.solids_volume : c.kinds[0].density_ratio;
  g.solids_fraction = g.solids_volume / (L * L * H - g.impeller_volume);
  // theta = rho N^2 D^2/(g (rho_s - rho) 2 a0), rho_s the volume-averaged solids density.
  g.gravity = g.revolutions_per_step * g.revolutions_per_step * d2 /
              (c.shields * (g.mean_density_ratio - 1.0) * 2.0 * g.a0);

  // The bed must lie below the impeller: its lowest point is the hub's (or the blades') lower edge.
  const double impeller_bottom =
      g.impeller_centre[2] + 0.5 - 0.5 * std::max(g.impeller.hub_height, g.impeller.blade_projected_height());
  const double a_max = *std::max_element(g.radius_per_kind.begin(), g.radius_per_kind.end());
  const double room = L * L * (impeller_bottom - 2 * a_max);
  if (g.solids_volume > kClosePacking * room)
    throw InputError(
        fmt::format("tank.spheres = {}: more spheres than fit below the impeller (solids volume {:.4g} "
                    "against {:.4g} at random close packing {} below its lower edge at z = {:.4g}); "
                    "accepted: M <= {}",
                    c.spheres, g.solids_volume, kClosePacking * room, kClosePacking, impeller_bottom,
                    (long long)(double(c.spheres) * kClosePacking * room / g.solids_volume)));
  g.bed_height_estimate = g.solids_volume / (L * L * kBedPacking);
  if (g.bed_height_estimate + 2 * a_max > impeller_bottom - 2 * a_max)
    throw InputError(
        fmt::format("tank.spheres = {}: a bed about {:.4g} thick (packing {}) reaches the impeller, whose "
                    "lower edge is {:.4g} above the floor; accepted: a bed top at least 2 a below it (M <= "
                    "{})",
                    c.spheres, g.bed_height_estimate, kBedPacking, impeller_bottom,
                    (long long)(double(c.spheres) * (impeller_bottom - 4 * a_max) / g.bed_height_estimate)));

  // Reference figures: Re_p_inf (Schiller-Naumann), Ar and Zwietering's theta_js with s = 6 (Eq. 2).
  const double u_inf = schiller_naumann_terminal_velocity(g.a0, g.mean_density_ratio, g.gravity, g.nu);
  g.settling_reynolds = 2.0 * g.a0 * u_inf / g.nu;
  const double d0 = 2.0 * g.a0;
  g.archimedes = g.gravity * (g.mean_density_ratio - 1.0) * d0 * d0 * d0 / (g.nu * g.nu);
  const double phi_m = 100.0 * g.solids_fraction * g.mean_density_ratio;
  g.zwietering_shields =
      36.0 * std::pow(phi_m, 0.26) * std::pow(g.archimedes, -0.1) * std::pow(d0 / g.impeller_diameter, -0.3);
  g.zwietering_speed_ratio = std::sqrt(g.zwietering_shields / c.shields);
  return g;
}

namespace {

// The impeller's surface for the sphere contact rule: signed distance, outward normal and the body's
// velocity Omega x r at the nearest surface point.
SurfaceQuery impeller_surface(const ibm::PitchedBladeTurbine& geometry, double margin) {
  auto shape = std::make_shared<ibm::PitchedBladeTurbineShape>(geometry);
  return [shape, margin](const ibm::RigidBodies& b, std::size_t body, const Eigen::Vector3d& x) {
    const ibm::Vec3 c{b.centre[0][body], b.centre[1][body], b.centre[2][body]};
    const ibm::Vec3 p{x[0], x[1], x[2]};
    particles::BodySurfacePoint out;
    if (!shape->near_lab(p, c, b.rotation[body], margin)) {
      out.distance = std::numeric_limits<double>::infinity();
      return out;
    }
    const auto s = shape->closest_lab(p, c, b.rotation[body]);
    out.distance = s.distance;
    out.normal = {s.normal[0], s.normal[1], s.normal[2]};
    const Eigen::Vector3d w(b.omega[0][body], b.omega[1][body], b.omega[2][body]);
    const Eigen::Vector3d surface_point = x - s.distance * out.normal;
    out.velocity = w.cross(surface_point - Eigen::Vector3d(c[0], c[1], c[2]));
    return out;
  };
}

} // namespace

TankState make_tank_state(const TankConfig& c, const TankGeometry& g, std::ostream* log) {
  TankState ts;
  SuspensionConfig sc = c.suspension;
  sc.lattice.size = {g.width, g.width, g.height};
  sc.lattice.boundaries = lbm::Boundaries::all_walls();
  sc.lattice.collision.tau = g.tau;
  sc.gravity = {0.0, 0.0, -g.gravity};
  sc.body_force = {0.0, 0.0, 0.0};
  if (sc.lubrication_reference_radius <= 0)
    sc.lubrication_reference_radius = g.a0; // the paper: s0 = 0.2 a0, s1 = 2e-4 a0
  std::size_t markers = 0;
  for (std::size_t k = 0; k < g.spheres_per_kind.size(); ++k)
    markers += std::size_t(g.spheres_per_kind[k]) *
               std::size_t(ibm::sphere_marker_count(g.radius_per_kind[k], sc.marker_spacing));
  const auto impeller_markers = ibm::pitched_blade_turbine_markers(g.impeller, sc.marker_spacing);
  ts.impeller_markers = impeller_markers.size();
  markers += impeller_markers.size();
  check_memory(sc, std::size_t(c.spheres), markers); // before calibrations and the bed take time

  // Input radii: given, or calibrated at the tank's viscosity (cached).
  std::vector<double> input_radius;
  for (std::size_t k = 0; k < c.kinds.size(); ++k) {
    if (c.kinds[k].input_radius > 0) {
      input_radius.push_back(c.kinds[k].input_radius);
      continue;
    }
    RadiusCalibrationKey key;
    key.radius = g.radius_per_kind[k];
    key.nu = g.nu;
    key.kernel = sc.kernel;
    key.marker_spacing = sc.marker_spacing;
    key.forcing_iterations = sc.forcing_iterations;
    key.collision = sc.lattice.collision.kind;
    input_radius.push_back(calibrated_input_radius(key, log));
  }

  // The start: a random bed on the floor (particles/bed_generator.hpp), the liquid at rest.
  std::vector<SphereInit> spheres;
  if (c.spheres > 0) {
    particles::BedConfig bc;
    bc.box = particles::Box::walls(Eigen::Vector3d(-0.5, -0.5, -0.5),
                                   Eigen::Vector3d(g.width - 0.5, g.width - 0.5, g.height - 0.5));
    bc.spheres = std::size_t(c.spheres);
    bc.kinds.clear();
    for (std::size_t k = 0; k < g.spheres_per_kind.size(); ++k)
      bc.kinds.push_back(particles::SphereKind{g.radius_per_kind[k], g.density_per_kind[k],
                                               double(g.spheres_per_kind[k]) / double(c.spheres), int(k)});
    bc.seed = c.bed_seed;
    bc.model = particles::CollisionModel{0.5, sc.collision.friction};
    bc.log = log;
    particles::BedResult bed;
    try {
      bed = particles::generate_bed(bc);
    } catch (const std::exception& e) {
      throw InputError(fmt::format("tank.spheres = {}: the bed could not be made ({})", c.spheres, e.what()));
    }
    const double impeller_bottom = g.impeller_centre[2] + 0.5 -
                                   0.5 * std::max(g.impeller.hub_height, g.impeller.blade_projected_height());
    if (bed.max_top >= impeller_bottom)
      throw InputError(
          fmt::format("tank.spheres = {}: the bed's highest sphere top ({:.4g} above the floor) reaches the "
                      "impeller's lower edge ({:.4g}); accepted: fewer spheres",
                      c.spheres, bed.max_top, impeller_bottom));
    if (log)
      *log << fmt::format("  bed: {} spheres, {:.3g} a0 thick (highest top {:.3g} a0), packing {:.3f}\n",
                          bed.spheres.size(), bed.bed_height / g.a0, bed.max_top / g.a0,
                          bed.packing_fraction);
    for (std::size_t i = 0; i < bed.spheres.size(); ++i) {
      SphereInit s;
      s.position = bed.spheres.position[i];
      s.radius = bed.spheres.radius[i];
      s.density = bed.spheres.density[i];
      s.type = bed.spheres.type[i];
      s.input_radius = input_radius[std::size_t(s.type)];
      s.id = std::int64_t(i);
      spheres.push_back(s);
    }
  }

  BodyInit imp;
  imp.name = "impeller";
  imp.markers = impeller_markers.markers;
  imp.kinematics = BodyKinematics::Rotating;
  imp.centre = {g.impeller_centre[0], g.impeller_centre[1], g.impeller_centre[2]};
  imp.angular_velocity = {0.0, 0.0, -g.angular_velocity}; // clockwise seen from the top: pumps down
  double a_max = 0;
  for (double a : g.radius_per_kind)
    a_max = std::max(a_max, a);
  imp.surface = impeller_surface(g.impeller, a_max + 1.0);
  ts.state = make_state(sc, spheres, {imp});
  return ts;
}

TankRunResult run_tank(const TankConfig& c, const TankRunOptions& o) {
  // The run's length is the case's: --revolutions is the override tank.revolutions (read_tank),
  // so that the resolved case holds it.
  const TankGeometry g = tank_geometry(c);
  if (o.log) {
    print_tank_setup(*o.log, c, g);
    *o.log << std::flush; // a log in a file shows the set-up while the bed and the lattice are built
  }

  TankState ts = make_tank_state(c, g, o.log);
  SystemState& state = ts.state;
  const auto& impeller_markers = ts.impeller_markers;
  const std::size_t impeller_body = state.body_count() - 1;
  TimeStep step = make_coupled_step(state);
  const std::string identity = case_identity(c.resolved_toml);

  RunFolder rf = open_run_folder(
      o.output, o.resume, o.overwrite, identity, c.resolved_toml, c.run.steps, std::nullopt,
      {{"config", c.resolved_toml}, {"case_file", c.source}, {"scenario", "tank"}}, [&](long long ck_step) {
        return fmt::format("--resume: the checkpoint is at step {} (tN = {:.3g}), beyond the run's {} steps; "
                           "raise --revolutions",
                           ck_step, double(ck_step) * g.revolutions_per_step, c.run.steps);
      });
  auto& folder = rf.folder;
  auto& out = rf.out;
  const auto& checkpoint_file = rf.checkpoint;
  out->set_attribute("/", "tank_steps_per_revolution", g.steps_per_revolution);
  out->set_attribute("/", "tank_height", double(g.height));
  out->set_attribute("/", "tank_width", double(g.width));
  out->set_attribute("/", "tank_impeller_diameter", g.impeller_diameter);
  out->set_attribute("/", "tank_a0", g.a0);
  out->set_attribute("/", "tank_tip_speed", g.tip_speed);

  TankDiagnostics diagnostics(*out, g, c.diagnostics, impeller_body);
  OutputIntervals iv = output_intervals(c.run);
  iv.body_interval = c.run.output_interval;
  OutputObserver writer(*out, iv);
  DriverConfig dc = driver_config(c.run, checkpoint_file, identity, o.log);
  const double rps = g.revolutions_per_step;
  dc.sim_time = [rps](long long n) { return double(n) * rps; };
  dc.time_unit.assign("rev");
  RunDriver driver(state, step, dc);
  driver.add(diagnostics); // before the output observer, whose commit then carries its rows too
  driver.add(writer);
  if (o.resume)
    driver.resume(checkpoint_file, true); // open_run_folder inspected it, checksums and all
  if (o.log) {
    step.describe(*o.log);
    *o.log << fmt::format("  {} markers ({} on the impeller); {} steps = {:.4g} revolutions into {}\n",
                          state.bodies.marker_count(), impeller_markers, c.run.steps,
                          double(c.run.steps) * rps, folder->path().string());
    if (o.resume)
      *o.log << fmt::format("  resumed from {} at step {} (tN = {:.4g})\n", checkpoint_file.string(),
                            state.step, double(state.step) * rps);
    *o.log << std::flush;
  }

  TankRunResult res;
  res.run = driver.run();
  auto& json = res.summary;
  json.set("case", c.source);
  json.set("preset", c.preset);
  json.set("output", folder->path().string());
  json.set("status", std::string(to_string(res.run.status)));
  if (!res.run.message.empty())
    json.set("error", res.run.message);
  json.set("spheres", c.spheres);
  json.set("revolutions", double(state.step) * rps);
  json.set("steps", state.step);
  json.set("steps_per_revolution", g.steps_per_revolution);
  json.set("tank_width", g.width);
  json.set("tank_height", g.height);
  json.set("cells", static_cast<long long>(state.fluid->cells()));
  json.set("impeller_diameter", g.impeller_diameter);
  json.set("impeller_volume_over_L3", g.impeller_volume / std::pow(double(g.width), 3));
  json.set("impeller_markers", static_cast<long long>(impeller_markers));
  json.set("markers", static_cast<long long>(state.bodies.marker_count()));
  json.set("tip_speed", g.tip_speed);
  json.set("tau", g.tau);
  json.set("nu", g.nu);
  json.set("gravity", g.gravity);
  json.set("solids_fraction", g.solids_fraction);
  json.set("shields", c.shields);
  json.set("reynolds", c.reynolds);
  json.set("settling_reynolds", g.settling_reynolds);
  json.set("zwietering_shields", g.zwietering_shields);
  json.set("resumed", driver.resumed());
  diagnostics.add_figures(json);
  add_timing_figures(json, step, driver, double(state.fluid->cells()), res.run);
  try {
    out->write_summary(json);
    if (!o.json.empty())
      json.write(o.json);
  } catch (const std::exception& e) {
    if (res.run.status != RunStatus::OutputFailed) {
      res.run.status = RunStatus::OutputFailed;
      res.run.message = fmt::format("writing summary.json failed: {}", e.what());
    }
  }
  if (res.run.status == RunStatus::Completed)
    folder->discard_previous();
  if (o.log) {
    step.timers().print(*o.log, res.run.wall_s);
    *o.log << prefetch_line(*state.fluid);
    *o.log << fmt::format("status {}; wrote {}\n", to_string(res.run.status), folder->path().string());
  }
  return res;
}

} // namespace lbmix::coupling
