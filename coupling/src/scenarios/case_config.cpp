#include "coupling/scenarios/case_config.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/config.hpp"

#include "ibm/kernel.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <stdexcept>

namespace lbmix::coupling {

namespace {

const std::vector<std::pair<std::string, ParticleIntegrator>>& integrator_choices() {
  static const std::vector<std::pair<std::string, ParticleIntegrator>> c{
      {"internal_momentum", ParticleIntegrator::InternalMomentum},
      {"split_derivative", ParticleIntegrator::SplitDerivative},
      {"rigid_internal_fluid", ParticleIntegrator::RigidInternalFluid}};
  return c;
}

constexpr const char* kFaceKeys[6] = {"x_minus", "x_plus", "y_minus", "y_plus", "z_minus", "z_plus"};

// Largest lattice velocity accepted for walls and driven spheres: LB is weakly compressible, and
// its errors grow with Ma^2 = 3 u^2; 0.3 is Ma ~ 0.5, beyond which results are not to be trusted.
constexpr double kMaxLatticeSpeed = 0.3;

std::vector<std::pair<std::string, lbm::CollisionKind>> collision_choices() {
  return {
      {"bgk", lbm::CollisionKind::BGK}, {"trt", lbm::CollisionKind::TRT}, {"mrt", lbm::CollisionKind::MRT}};
}

std::vector<std::pair<std::string, ibm::Kernel>> kernel_choices() {
  std::vector<std::pair<std::string, ibm::Kernel>> out;
  for (auto k : {ibm::Kernel::Roma3, ibm::Kernel::Peskin4, ibm::Kernel::Cosine4, ibm::Kernel::Linear2})
    out.emplace_back(std::string(ibm::kernel_name(k)), k);
  return out;
}

Eigen::Vector3d vec(const std::array<double, 3>& a) {
  return {a[0], a[1], a[2]};
}

void read_domain_and_boundaries(ConfigReader& r, lbm::LatticeConfig& lc) {
  const lbm::LatticeConfig def{};
  const std::array<double, 3> def_size{double(def.size[0]), double(def.size[1]), double(def.size[2])};
  // 4 nodes is the least a wall-bounded axis with a sphere support needs; 4096 keeps idx in range.
  const auto size = r.get_vec3("domain.size", def_size, 4, 4096, "nodes");
  bool whole = true;
  for (int a = 0; a < 3; ++a) {
    whole = whole && size[a] == std::floor(size[a]);
    lc.size[a] = int(size[a]);
  }
  if (!whole)
    r.add_error("domain.size",
                fmt::format("domain.size = [{}, {}, {}]: each entry must be a whole number of nodes "
                            "in [4, 4096]",
                            size[0], size[1], size[2]));

  for (int f = 0; f < 6; ++f) {
    const std::string key = fmt::format("boundaries.{}", kFaceKeys[f]);
    const auto type = r.get_choice(key, "periodic", {"periodic", "wall"});
    lc.boundaries.faces[f].type = type == "wall" ? lbm::FaceType::Wall : lbm::FaceType::Periodic;
    const std::string vkey = key + "_velocity";
    const bool given = r.has(vkey);
    const auto v = r.get_vec3(vkey, std::array<double, 3>{0, 0, 0}, -kMaxLatticeSpeed, kMaxLatticeSpeed,
                              "lattice velocity");
    lc.boundaries.faces[f].velocity = v;
    const int normal = f / 2;
    if (given && type == "periodic" && (v[0] != 0 || v[1] != 0 || v[2] != 0))
      r.add_error(vkey, fmt::format("{} = [{}, {}, {}] is set but {} is \"periodic\"; a velocity needs "
                                    "{} = \"wall\"",
                                    vkey, v[0], v[1], v[2], key, key));
    else if (v[normal] != 0)
      r.add_error(vkey, fmt::format("{} has a component {} normal to the wall (along {}); a bounce-back wall "
                                    "moves in its own plane only: accepted {}[{}] = 0",
                                    vkey, v[normal], "xyz"[normal], vkey, normal));
  }
  for (int a = 0; a < 3; ++a) {
    const auto lo = lc.boundaries.faces[2 * a].type, hi = lc.boundaries.faces[2 * a + 1].type;
    // Reported at the face the file sets (so the message carries its line).
    const std::string lo_key = fmt::format("boundaries.{}", kFaceKeys[2 * a]);
    if (lo != hi)
      r.add_error(r.has(lo_key) ? lo_key : fmt::format("boundaries.{}", kFaceKeys[2 * a + 1]),
                  fmt::format("boundaries.{} = \"{}\" and boundaries.{} = \"{}\": a periodic face must be "
                              "paired with a periodic face (accepted: both \"periodic\" or both \"wall\")",
                              kFaceKeys[2 * a], lo == lbm::FaceType::Wall ? "wall" : "periodic",
                              kFaceKeys[2 * a + 1], hi == lbm::FaceType::Wall ? "wall" : "periodic"));
  }
}

void read_fluid(ConfigReader& r, SuspensionConfig& sc) {
  const lbm::CollisionConfig def{};
  auto& cc = sc.lattice.collision;
  bool has_nu = r.has("fluid.nu"), has_tau = r.has("fluid.tau");
  if (has_nu && has_tau && r.overridden("fluid.nu") != r.overridden("fluid.tau")) {
    // One set on the command line replaces the other from the file (--set fluid.nu=... on a case
    // that gives tau).
    const bool nu_wins = r.overridden("fluid.nu");
    r.ignore(nu_wins ? "fluid.tau" : "fluid.nu");
    (nu_wins ? has_tau : has_nu) = false;
  }
  if (has_nu && has_tau)
    r.add_error("fluid.tau", "fluid.nu and fluid.tau are both given; give one (tau = 3 nu + 1/2)");
  // tau in (0.5, 30], nu = (tau - 1/2)/3 in (0, 29.5/3]. The getters return NaN (their
  // default here) for a value out of range, which they report themselves.
  const double out = std::numeric_limits<double>::quiet_NaN();
  if (has_nu) {
    const double nu = r.get_double("fluid.nu", out, 0.0, max_nu, "lattice units (tau = 3 nu + 1/2 <= 30)");
    if (!std::isnan(nu)) {
      cc.tau = lbm::tau_from_viscosity(nu);
      if (!(nu > 0.0))
        r.add_error("fluid.nu", fmt::format("fluid.nu = {} gives tau = {} <= 0.5 (zero viscosity); "
                                            "accepted: nu in (0, {}]",
                                            nu, cc.tau, max_nu));
    }
  }
  if (has_tau || !has_nu) {
    cc.tau = r.get_double("fluid.tau", has_tau ? out : def.tau, 0.5, max_tau);
    if (std::isnan(cc.tau))
      cc.tau = def.tau; // reported
    else if (!(cc.tau > 0.5))
      r.add_error("fluid.tau", fmt::format("fluid.tau = {} <= 0.5 is a zero or negative viscosity "
                                           "(nu = (tau - 1/2)/3); accepted: tau in (0.5, 30]",
                                           cc.tau));
  }
  read_collision_section(r, cc);
  sc.body_force = r.get_vec3("fluid.body_force", sc.body_force, -1.0, 1.0, "lattice force density");
  read_prefetch_key(r, sc.lattice);
}

} // namespace

void read_prefetch_key(ConfigReader& r, lbm::LatticeConfig& lc) {
  const int pf = lc.prefetch_bytes;
  const auto bytes = r.get_int_or_word("fluid.prefetch_bytes", "auto",
                                       pf == lbm::prefetch_auto ? std::nullopt : std::optional<long long>(pf),
                                       0, lbm::max_prefetch_bytes, "bytes");
  lc.prefetch_bytes = bytes ? int(*bytes) : lbm::prefetch_auto;
}

void read_collision_section(ConfigReader& r, lbm::CollisionConfig& cc) {
  const lbm::CollisionConfig def{};
  cc.kind = r.get_enum("fluid.collision", std::optional(def.kind), collision_choices());
  cc.magic = r.get_double("fluid.magic", def.magic, 1e-6, 100.0);
  // MRT rates: closed ranges here, lbm::validate (below) rejects the ends of (0, 2).
  cc.mrt.s_e = r.get_double("fluid.mrt.s_e", def.mrt.s_e, 0.0, 2.0);
  cc.mrt.s_eps = r.get_double("fluid.mrt.s_eps", def.mrt.s_eps, 0.0, 2.0);
  cc.mrt.s_q = r.get_double("fluid.mrt.s_q", def.mrt.s_q, 0.0, 2.0);
  cc.mrt.s_pi = r.get_double("fluid.mrt.s_pi", def.mrt.s_pi, 0.0, 2.0);
  cc.mrt.s_m = r.get_double("fluid.mrt.s_m", def.mrt.s_m, 0.0, 2.0);
}

void read_ibm_section(ConfigReader& r, SuspensionConfig& sc) {
  const SuspensionConfig def{};
  sc.kernel = r.get_enum("ibm.kernel", std::optional(def.kernel), kernel_choices());
  // Suspension accepts (0.05, 2]; below 0.1 the marker count explodes for nothing.
  sc.marker_spacing = r.get_double("ibm.marker_spacing", def.marker_spacing, 0.1, 2.0, "lattice spacings");
  sc.forcing_iterations = int(r.get_int("ibm.iterations", def.forcing_iterations, 1, 50));
  sc.forcing_tolerance = r.get_double("ibm.tolerance", def.forcing_tolerance, 0.0, 1.0, "lattice velocity");
}

void read_particle_section(ConfigReader& r, SuspensionConfig& sc, bool with_gravity) {
  const SuspensionConfig def{};
  if (with_gravity)
    sc.gravity = vec(r.get_vec3("particles.gravity",
                                std::array<double, 3>{def.gravity[0], def.gravity[1], def.gravity[2]}, -1.0,
                                1.0, "lattice acceleration"));
  sc.collision.restitution = r.get_double("particles.restitution", def.collision.restitution, 0.0, 1.0);
  sc.collision.friction = r.get_double("particles.friction", def.collision.friction, 0.0, 10.0);
  sc.lubrication = r.get_bool("particles.lubrication", def.lubrication);
  sc.lubrication_s0_over_a = r.get_double("particles.s0_over_a", def.lubrication_s0_over_a, 0.0, 1.0);
  sc.lubrication_s1_over_a = r.get_double("particles.s1_over_a", def.lubrication_s1_over_a, 0.0, 1.0);
  sc.lubrication_reference_radius = r.get_double(
      "particles.reference_radius", def.lubrication_reference_radius, 0.0, 1e4, "lattice spacings");
  sc.lubrication_model = r.get_enum(
      "particles.lubrication_model", std::optional(def.lubrication_model),
      {{"exact", particles::LubricationModel::Exact}, {"paper", particles::LubricationModel::Paper}});
  if (sc.lubrication && sc.lubrication_model == particles::LubricationModel::Exact &&
      !(sc.lubrication_s1_over_a > 0.0))
    r.add_error("particles.s1_over_a",
                fmt::format("particles.s1_over_a = {}: the exact lubrication model saturates at s1 > 0 "
                            "(accepted: (0, 1])",
                            sc.lubrication_s1_over_a));
  if (sc.lubrication && sc.lubrication_model == particles::LubricationModel::Paper &&
      !(sc.lubrication_s1_over_a < sc.lubrication_s0_over_a))
    r.add_error(
        "particles.s1_over_a",
        fmt::format("particles.s1_over_a = {} must be below particles.s0_over_a = {} (the lubrication "
                    "force acts for gaps in [s1, s0], paper Eq. 4)",
                    sc.lubrication_s1_over_a, sc.lubrication_s0_over_a));
  sc.integrator = r.get_enum("particles.integrator", std::optional(def.integrator), integrator_choices());
}

namespace {

std::string integrator_name(ParticleIntegrator k) {
  for (const auto& [name, value] : integrator_choices())
    if (value == k)
      return name;
  return "?";
}

void read_spheres(ConfigReader& r, CaseConfig& c) {
  const SphereInit def{};
  const std::size_t n = r.table_count("spheres");
  c.spheres.resize(n);
  const double big = 1e6;
  for (std::size_t i = 0; i < n; ++i) {
    auto key = [&](const char* k) { return ConfigReader::element("spheres", i, k); };
    auto& s = c.spheres[i];
    const std::size_t problems = r.problems().size();
    s.position = vec(r.get_vec3(key("position"), {}, -big, big, "lattice spacings"));
    if (r.problems().size() > problems) // reported; NaN keeps the whole-case checks off this sphere
      s.position = vec({std::nan(""), std::nan(""), std::nan("")});
    s.radius = r.get_double(key("radius"), def.radius, 0.5, 1000.0, "lattice spacings");
    s.input_radius = r.get_double(key("input_radius"), def.input_radius, 0.0, 1000.0, "lattice spacings");
    s.density = r.get_double(key("density"), def.density, 1e-3, 1e4, "rho_p/rho_f");
    s.motion = r.get_enum(
        key("motion"), std::optional(def.motion),
        {{"free", SphereMotion::Free}, {"fixed", SphereMotion::Fixed}, {"driven", SphereMotion::Driven}});
    const bool has_v = r.has(key("velocity")), has_w = r.has(key("angular_velocity"));
    s.velocity = vec(r.get_vec3(key("velocity"), std::array<double, 3>{0, 0, 0}, -kMaxLatticeSpeed,
                                kMaxLatticeSpeed, "lattice velocity"));
    // |omega| a is the surface speed: a = 1000 at 0.3 is the largest that could make sense.
    s.angular_velocity = vec(
        r.get_vec3(key("angular_velocity"), std::array<double, 3>{0, 0, 0}, -0.3, 0.3, "rad per time step"));
    s.type = int(r.get_int(key("type"), def.type, 0, 1000000));

    if (s.motion == SphereMotion::Fixed &&
        ((has_v && s.velocity.norm() > 0) || (has_w && s.angular_velocity.norm() > 0)))
      r.add_error(has_v ? key("velocity") : key("angular_velocity"),
                  fmt::format("{}: spheres[{}] is \"fixed\" but has a velocity or angular velocity; a fixed "
                              "sphere does not move (use motion = \"driven\" for a prescribed motion)",
                              has_v ? key("velocity") : key("angular_velocity"), i));
    const double surface_speed = s.velocity.norm() + s.angular_velocity.norm() * s.radius;
    if (s.motion == SphereMotion::Driven && surface_speed > kMaxLatticeSpeed)
      r.add_error(key("angular_velocity"),
                  fmt::format("spheres[{}].velocity and .angular_velocity: the driven surface speed |U| + "
                              "|Omega| a = {:.4g} exceeds {} (lattice Mach number too high); lower them",
                              i, surface_speed, kMaxLatticeSpeed));
    if (s.input_radius > s.radius + 2.0)
      r.add_error(key("input_radius"),
                  fmt::format("spheres[{}].input_radius = {} is more than 2 spacings above radius = {}; the "
                              "hydrodynamic radius exceeds the input radius by ~0.5 (see lbmix calibrate)",
                              i, s.input_radius, s.radius));
    if (s.motion == SphereMotion::Free) {
      // The velocity update's stability limit (suspension.hpp): the internal-momentum update
      // (Breugem 2012) holds down to rho_p/rho_f ~ 0.3; the split derivative is a lagged series
      // of ratio rho_f/rho_p, so it needs rho_p > rho_f; the rigid-internal-fluid form divides by
      // m_p - m_f and was measured to diverge well above that: a = 4 spheres at 2.0 in the closed
      // settling box and at 2.2 in a periodic 20^3 box with tau = 1 (exit 3 within 200 steps),
      // stable from 2.3: accepted above 2.4.
      const auto integrator = c.suspension.integrator;
      const double min_density = integrator == ParticleIntegrator::InternalMomentum     ? 0.3
                                 : integrator == ParticleIntegrator::RigidInternalFluid ? 2.4
                                                                                        : 1.0;
      if (!(s.density > min_density))
        r.add_error(
            key("density"),
            fmt::format("spheres[{}].density = {}: a free sphere with particles.integrator = \"{}\" needs "
                        "density > {} (rho_p/rho_f; the velocity update is unstable below); accepted ({}, "
                        "1e4]",
                        i, s.density, integrator_name(c.suspension.integrator), min_density, min_density));
    }
  }
}

} // namespace

void read_run_section(ConfigReader& r, RunControl& rc, const std::array<int, 3>& size,
                      const RunControl& def) {
  const long long big = 1'000'000'000'000LL;
  rc.steps = r.get_int("run.steps", def.steps, 0, big, "time steps");
  rc.output_interval =
      r.get_int("run.output_interval", def.output_interval, 0, big, "time steps (0: start and end only)");
  rc.slice_interval = r.get_int("run.slice_interval", rc.output_interval, 0, big, "time steps (0: none)");
  rc.field_interval = r.get_int("run.field_interval", def.field_interval, 0, big, "time steps (0: none)");
  const auto axis = r.get_choice("run.slice_axis", "y", {"x", "y", "z"});
  rc.slice_axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
  const int n = size[std::size_t(rc.slice_axis)];
  rc.slice_index = int(r.get_int("run.slice_index", n / 2, 0, n - 1, "node index"));
  rc.sphere_series_max = r.get_int("run.sphere_series_max", def.sphere_series_max, 0, 1'000'000, "spheres");
  rc.progress_interval_s = r.get_double("run.progress_interval_s", def.progress_interval_s, 0.0, 1e6, "s");
  rc.max_fluid_speed =
      r.get_double("run.max_fluid_speed", def.max_fluid_speed, 0.01, 10.0, "lattice velocity");
  rc.check_interval =
      r.get_int("run.check_interval", def.check_interval, 0, big, "time steps (0: at checkpoints)");
  rc.checkpoint_interval = r.get_int("run.checkpoint_interval", def.checkpoint_interval, 0, big,
                                     "time steps (0: none by step count)");
  rc.checkpoint_wall_interval_s =
      r.get_double("run.checkpoint_wall_interval_s", def.checkpoint_wall_interval_s, 0.0, 1e9,
                   "wall seconds (0: none by time)");
}

namespace {

void read_units(ConfigReader& r, CaseConfig& c) {
  if (!r.has("units"))
    return;
  const double dx = r.get_double("units.dx_m", {}, 1e-12, 1e6, "m");
  const double dt = r.get_double("units.dt_s", {}, 1e-15, 1e6, "s");
  const double rho = r.get_double("units.rho_kg_m3", {}, 1e-6, 1e6, "kg/m^3");
  if (!r.problems().empty())
    return;
  const double nu_si = lbm::viscosity_from_tau(c.suspension.lattice.collision.tau) * dx * dx / dt;
  try {
    c.units.emplace(dx, dt, rho, nu_si);
  } catch (const InputError& e) {
    r.add_error("units", fmt::format("units: {}", e.what()));
  }
}

} // namespace

std::string case_identity(const std::string& toml) {
  // Drops the keys that a continuation may change ([run] steps and intervals, [tank] revolutions,
  // [fluid] prefetch_bytes: where the step looks ahead, never what it computes); everything else
  // must match.
  static const char* const kFree[] = {"steps", "checkpoint_interval", "checkpoint_wall_interval_s",
                                      "progress_interval_s"};
  static const char* const kFreeTank[] = {"revolutions"};
  static const char* const kFreeFluid[] = {"prefetch_bytes"};
  std::string out, section;
  std::size_t pos = 0;
  while (pos < toml.size()) {
    auto end = toml.find('\n', pos);
    if (end == std::string::npos)
      end = toml.size();
    const std::string line = toml.substr(pos, end - pos);
    pos = end + 1;
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#')
      continue;
    if (line[first] == '[') {
      section = line.substr(first);
      out += line + "\n";
      continue;
    }
    bool skip = false;
    auto drop = [&](const char* k) {
      const std::string key(k);
      if (line.compare(first, key.size(), key) == 0) {
        const auto after = line.find_first_not_of(" \t", first + key.size());
        skip = skip || (after != std::string::npos && line[after] == '=');
      }
    };
    if (section == "[run]")
      for (const char* k : kFree)
        drop(k);
    if (section == "[tank]")
      for (const char* k : kFreeTank)
        drop(k);
    if (section == "[fluid]")
      for (const char* k : kFreeFluid)
        drop(k);
    if (!skip)
      out += line + "\n";
  }
  return out;
}

std::string_view face_key(int face) {
  if (face < 0 || face > 5)
    throw std::out_of_range("face_key: face must be 0..5");
  return kFaceKeys[face];
}

std::vector<CaseProblem> sphere_overlaps(const lbm::LatticeConfig& lattice,
                                         const std::vector<SphereInit>& spheres) {
  std::vector<CaseProblem> out;
  const auto& n = lattice.size;
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    const auto& s = spheres[i];
    for (int a = 0; a < 3; ++a) {
      const double lo = -0.5, hi = n[a] - 0.5;
      if (lattice.boundaries.periodic(a)) {
        // Suspension's rule: the sphere (and its IB support) must not touch its own image.
        if (2 * s.radius + 2 >= n[a])
          out.push_back(
              {fmt::format("spheres[{}].radius", i),
               fmt::format("spheres[{}].radius = {}: the sphere does not fit the periodic length {} along "
                           "{}; accepted: 2 radius + 2 < {}",
                           i, s.radius, n[a], "xyz"[a], n[a])});
        continue;
      }
      if (2 * s.radius > hi - lo) {
        out.push_back({fmt::format("spheres[{}].radius", i),
                       fmt::format("spheres[{}].radius = {}: the sphere does not fit between the {} walls "
                                   "({} cells apart); accepted: 2 radius <= {}",
                                   i, s.radius, "xyz"[a], hi - lo, hi - lo)});
        continue;
      }
      if (s.position[a] - s.radius < lo || s.position[a] + s.radius > hi)
        out.push_back(
            {fmt::format("spheres[{}].position", i),
             fmt::format("spheres[{}] (centre [{}, {}, {}], radius {}) overlaps the {} walls at {} and "
                         "{}; accepted centre range along {}: [{}, {}]",
                         i, s.position[0], s.position[1], s.position[2], s.radius, "xyz"[a], lo, hi, "xyz"[a],
                         lo + s.radius, hi - s.radius)});
    }
  }
  for (std::size_t i = 0; i < spheres.size(); ++i)
    for (std::size_t j = i + 1; j < spheres.size(); ++j) {
      Eigen::Vector3d d = spheres[j].position - spheres[i].position;
      for (int a = 0; a < 3; ++a)
        if (lattice.boundaries.periodic(a))
          d[a] -= n[a] * std::round(d[a] / n[a]);
      const double gap = d.norm() - spheres[i].radius - spheres[j].radius;
      if (gap < 0.0)
        out.push_back(
            {fmt::format("spheres[{}].position", j),
             fmt::format("spheres[{}] and spheres[{}] overlap (surface gap {:.4g} lattice spacings; "
                         "accepted: gap >= 0)",
                         i, j, gap)});
    }
  return out;
}

CaseConfig read_case(ConfigReader& r) {
  CaseConfig c;
  c.source = r.source_name();
  read_domain_and_boundaries(r, c.suspension.lattice);
  read_fluid(r, c.suspension);
  read_ibm_section(r, c.suspension);
  read_particle_section(r, c.suspension, true);
  read_spheres(r, c);
  read_run_section(r, c.run, c.suspension.lattice.size, RunControl{});
  read_units(r, c);

  // Whole-case checks, on values that read cleanly (a wrong value was replaced by its default).
  try {
    lbm::validate(c.suspension.lattice);
  } catch (const std::invalid_argument& e) {
    // tau and face pairing are reported above with their keys; this catches the rest (MRT rates).
    if (r.problems().empty())
      r.add_error("fluid", fmt::format("fluid: {}", e.what()));
  }
  for (const auto& p : sphere_overlaps(c.suspension.lattice, c.spheres))
    r.add_error(p.key, p.message);
  // A driven sphere moves with its prescribed velocity through everything (it has infinite mass
  // for the event scheme): it must not reach a wall within the run.
  for (std::size_t i = 0; i < c.spheres.size(); ++i) {
    const auto& s = c.spheres[i];
    if (s.motion != SphereMotion::Driven)
      continue;
    for (int a = 0; a < 3; ++a) {
      if (c.suspension.lattice.boundaries.periodic(a) || s.velocity[a] == 0.0)
        continue;
      const double end = s.position[a] + s.velocity[a] * double(c.run.steps);
      const double lo = -0.5 + s.radius, hi = c.suspension.lattice.size[a] - 0.5 - s.radius;
      if (end < lo || end > hi)
        r.add_error(
            ConfigReader::element("spheres", i, "velocity"),
            fmt::format("spheres[{}].velocity: the driven sphere would reach the {} wall within "
                        "run.steps = {} (centre {} at the end; accepted [{}, {}]); lower the velocity or "
                        "the steps",
                        i, "xyz"[a], c.run.steps, end, lo, hi));
    }
  }
  r.finish();
  c.resolved_toml = r.resolved_toml();
  return c;
}

CaseConfig read_case_file(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  auto r = ConfigReader::from_file(file);
  for (const auto& o : overrides)
    r.set_override(o);
  return read_case(r);
}

CaseConfig read_case_string(std::string_view text, std::string source_name,
                            const std::vector<std::string>& overrides) {
  auto r = ConfigReader::from_string(text, std::move(source_name));
  for (const auto& o : overrides)
    r.set_override(o);
  return read_case(r);
}

} // namespace lbmix::coupling
