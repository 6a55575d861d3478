#include "coupling/scenarios/run_output.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/output_folder.hpp"
#include "coupling/run/progress.hpp"
#include "coupling/run/timers.hpp"
#include "coupling/io/units.hpp"

#include "particles/sphere_set.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>

namespace lbmix::coupling {

namespace {

constexpr const char* kSphereColumns = "step,t,x,y,z,ux,uy,uz,wx,wy,wz,fx,fy,fz,tx,ty,tz,flx,fly,flz";

double motion_code(SphereMotion m) {
  return m == SphereMotion::Free ? 0.0 : m == SphereMotion::Fixed ? 1.0 : 2.0;
}

// The component `k` of each vector, as one array (SoA for RunOutput).
std::vector<double> component(const std::vector<Eigen::Vector3d>& v, int k) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = v[i][k];
  return out;
}

} // namespace

void IntervalStats::add(const StepReport& r) {
  no_slip_max = std::max(no_slip_max, r.no_slip.max);
  sphere_events += static_cast<long long>(r.events.sphere_events);
  wall_events += static_cast<long long>(r.events.wall_events);
}

SuspensionOutput::SuspensionOutput(RunOutput& out, const CaseConfig& c) : out_(out), case_(c) {
  const auto& n = c.suspension.lattice.size;
  if (c.run.field_interval > 0 || c.run.slice_interval > 0)
    rho_.assign(std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]), 0.0);
}

double SuspensionOutput::time_si(long long step) const {
  return case_.units ? case_.units->time_si(double(step)) : double(step);
}

FluidState SuspensionOutput::measure_fluid(Suspension& s) {
  auto& lat = s.lattice();
  if (rho_.empty())
    s.update_velocity_field();
  else
    lat.compute_macroscopic(rho_.data(), lat.velocity(0), lat.velocity(1), lat.velocity(2));
  FluidState f;
  f.kinetic_energy = lat.kinetic_energy();
  f.mass = lat.total_mass();
  const double *ux = lat.velocity(0), *uy = lat.velocity(1), *uz = lat.velocity(2);
  const std::ptrdiff_t cells = static_cast<std::ptrdiff_t>(lat.cells());
  double umax2 = 0.0;
  bool finite = true;
  // max and && are exact in any order: the result does not depend on the thread count.
#pragma omp parallel for reduction(max : umax2) reduction(&& : finite) schedule(static)
  for (std::ptrdiff_t i = 0; i < cells; ++i) {
    const double u2 = ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i];
    finite = finite && std::isfinite(u2);
    umax2 = std::max(umax2, u2);
  }
  f.max_speed = std::sqrt(umax2);
  if (!finite || !std::isfinite(f.kinetic_energy) || !std::isfinite(f.mass))
    throw NumericalError(
        fmt::format("the fluid has non-finite values at step {} (kinetic energy {}, mass {}): "
                    "the run became unstable",
                    s.time(), f.kinetic_energy, f.mass));
  if (f.max_speed > case_.run.max_fluid_speed)
    throw NumericalError(
        fmt::format("the fluid speed reached {:.4g} at step {}, above run.max_fluid_speed = {} "
                    "(lattice Mach number {:.3g}): the run is unstable or under-resolved",
                    f.max_speed, s.time(), case_.run.max_fluid_speed, f.max_speed / lattice_sound_speed));
  return f;
}

void SuspensionOutput::write_spheres(const Suspension& s) {
  const auto& sp = s.spheres();
  const std::size_t n = sp.size();
  const long long step = s.time();
  const double t = time_si(step);
  const auto series_n = std::min<std::size_t>(n, std::size_t(case_.run.sphere_series_max));
  for (std::size_t i = 0; i < series_n; ++i) {
    std::vector<double> row{double(step), t};
    for (const auto* v : {&sp.position[i], &sp.velocity[i], &sp.angular_velocity[i], &s.ib_force()[i],
                          &s.ib_torque()[i], &s.lubrication_force()[i]})
      row.insert(row.end(), {(*v)[0], (*v)[1], (*v)[2]});
    out_.append_series(fmt::format("sphere_{:04d}", i), row, kSphereColumns);
  }
  if (n == 0)
    return;
  const auto x = component(sp.position, 0), y = component(sp.position, 1), z = component(sp.position, 2);
  std::vector<double> motion(n);
  for (std::size_t i = 0; i < n; ++i)
    motion[i] = motion_code(s.sphere_init()[i].motion);
  struct Named {
    const char* name;
    const std::vector<Eigen::Vector3d>* v;
  };
  const Named vectors[] = {{"velocity", &sp.velocity},
                           {"angular_velocity", &sp.angular_velocity},
                           {"ib_force", &s.ib_force()},
                           {"ib_torque", &s.ib_torque()},
                           {"lubrication_force", &s.lubrication_force()}};
  std::vector<std::vector<double>> comps;
  comps.reserve(3 * std::size(vectors));
  for (const auto& v : vectors)
    for (int k = 0; k < 3; ++k)
      comps.push_back(component(*v.v, k));
  std::vector<PointColumns> cols;
  cols.push_back({"radius", {std::span<const double>(sp.radius)}});
  cols.push_back({"motion", {std::span<const double>(motion)}});
  for (std::size_t j = 0; j < std::size(vectors); ++j)
    cols.push_back({vectors[j].name,
                    {std::span<const double>(comps[3 * j]), std::span<const double>(comps[3 * j + 1]),
                     std::span<const double>(comps[3 * j + 2])}});
  out_.write_points("spheres", step, t, x, y, z, cols);
}

void SuspensionOutput::write_global(const Suspension& s, const IntervalStats& stats,
                                    const FluidState& fluid) {
  const long long step = s.time();
  const auto& rep = s.last_report();
  std::vector<double> row{double(step), double(step)};
  std::string columns = "step,t";
  if (case_.units) {
    row.push_back(time_si(step));
    columns += ",t_s";
  }
  row.insert(row.end(), {particles::kinetic_energy(s.spheres()), fluid.kinetic_energy, fluid.mass,
                         fluid.max_speed, stats.no_slip_max, rep.no_slip.rms, double(rep.forcing_iterations),
                         double(stats.sphere_events), double(stats.wall_events)});
  columns += ",sphere_kinetic_energy,fluid_kinetic_energy,fluid_mass,fluid_max_speed,no_slip_max,no_slip_rms,"
             "forcing_iterations,sphere_events,wall_events";
  out_.append_series("global", row, columns);
}

void SuspensionOutput::write_slice(const Suspension& s) {
  const auto& lat = s.lattice();
  const auto n = lat.size();
  const std::array<std::size_t, 3> dims{std::size_t(n[0]), std::size_t(n[1]), std::size_t(n[2])};
  const int axis = case_.run.slice_axis;
  const std::size_t index = std::size_t(case_.run.slice_index);
  const std::size_t cells = lat.cells();
  std::vector<double> sl[4];
  for (int k = 0; k < 3; ++k)
    sl[k] = extract_slice<double>(std::span<const double>(lat.velocity(k), cells), dims, axis, index);
  sl[3] = extract_slice<double>(std::span<const double>(rho_), dims, axis, index);
  XdmfBlock block;
  block.dims = dims;
  block.dims[std::size_t(axis)] = 1;
  block.origin[std::size_t(axis)] = double(index);
  out_.write_field<double>(fmt::format("slice_{}", "xyz"[axis]), s.time(), time_si(s.time()), block,
                           {{"velocity", {sl[0], sl[1], sl[2]}}, {"density", {sl[3]}}}, Stored::float32);
}

void SuspensionOutput::write_fields(const Suspension& s) {
  const auto& lat = s.lattice();
  const auto n = lat.size();
  const std::size_t cells = lat.cells();
  XdmfBlock block;
  block.dims = {std::size_t(n[0]), std::size_t(n[1]), std::size_t(n[2])};
  out_.write_field<double>(
      "fluid", s.time(), time_si(s.time()), block,
      {{"velocity",
        {std::span<const double>(lat.velocity(0), cells), std::span<const double>(lat.velocity(1), cells),
         std::span<const double>(lat.velocity(2), cells)}},
       {"density", {std::span<const double>(rho_)}}},
      Stored::float32);
}

namespace {

bool due(long long step, long long interval, long long last) {
  return step == 0 || step == last || (interval > 0 && step % interval == 0);
}

void add_sphere_figures(FlatJson& json, const Suspension& s, const std::optional<Units>& units) {
  const auto& sp = s.spheres();
  if (sp.size() > 16)
    return;
  for (std::size_t i = 0; i < sp.size(); ++i) {
    const std::string p = fmt::format("sphere{}_", i);
    for (int k = 0; k < 3; ++k)
      json.set(p + "xyz"[k], sp.position[i][k]);
    for (int k = 0; k < 3; ++k)
      json.set(p + "u" + "xyz"[k], sp.velocity[i][k]);
    for (int k = 0; k < 3; ++k)
      json.set(p + "w" + "xyz"[k], sp.angular_velocity[i][k]);
    for (int k = 0; k < 3; ++k)
      json.set(p + "f" + "xyz"[k], s.ib_force()[i][k]);
    for (int k = 0; k < 3; ++k)
      json.set(p + "t" + "xyz"[k], s.ib_torque()[i][k]);
    if (units)
      for (int k = 0; k < 3; ++k)
        json.set(p + "u" + "xyz"[k] + "_m_s", units->velocity_si(sp.velocity[i][k]));
  }
}

void print_setup(std::ostream& os, const CaseConfig& c, const Suspension& s,
                 const std::filesystem::path& out) {
  const auto& lc = c.suspension.lattice;
  os << fmt::format("lbmix run: {}\n", c.source);
  os << fmt::format("  box {} x {} x {} nodes, faces", lc.size[0], lc.size[1], lc.size[2]);
  for (int f = 0; f < 6; ++f) {
    const auto& face = lc.boundaries.faces[f];
    os << ' ' << face_key(f) << '=' << (face.type == lbm::FaceType::Wall ? "wall" : "periodic");
    if (face.type == lbm::FaceType::Wall &&
        (face.velocity[0] != 0 || face.velocity[1] != 0 || face.velocity[2] != 0))
      os << fmt::format("({},{},{})", face.velocity[0], face.velocity[1], face.velocity[2]);
  }
  os << '\n';
  os << fmt::format("  fluid {} tau = {} (nu = {:.6g}), body force [{}, {}, {}]; {} spheres\n",
                    lbm::to_string(lc.collision.kind), lc.collision.tau, s.fluid_viscosity(),
                    c.suspension.body_force[0], c.suspension.body_force[1], c.suspension.body_force[2],
                    s.spheres().size());
  os << fmt::format("  {} steps; output every {}, slice every {}, 3-D fields every {}; into {}\n",
                    c.run.steps, c.run.output_interval, c.run.slice_interval, c.run.field_interval,
                    out.string());
  if (c.units) {
    FlowScale fs;
    if (!c.spheres.empty()) {
      fs.length_name = "d (sphere 0)";
      fs.length_m = c.units->length_si(2 * c.spheres[0].radius);
    } else {
      fs.length_name = "box x";
      fs.length_m = c.units->length_si(lc.size[0]);
    }
    double u = 0;
    for (const auto& f : lc.boundaries.faces)
      u = std::max(u, std::hypot(f.velocity[0], f.velocity[1], f.velocity[2]));
    for (const auto& sp : c.spheres)
      u = std::max(u, sp.velocity.norm() + sp.angular_velocity.norm() * sp.radius);
    fs.velocity_name = "U (fastest wall or driven surface)";
    fs.velocity_m_s = c.units->velocity_si(u);
    c.units->print_table(os, fs);
  }
}

} // namespace

FlatJson run_case(const CaseConfig& c, const RunCaseOptions& o) {
  // 1. The Suspension first: its checks (overlaps, lattice) throw InputError before any output.
  Suspension s(c.suspension, c.spheres);
  // 2. The folder: refuses a non-empty one unless overwrite (InputError, nothing touched).
  auto folder = OutputFolder::create(o.output, o.overwrite);
  {
    std::ofstream cfg(folder.file("config.toml"));
    cfg << c.resolved_toml;
    if (!cfg)
      throw std::runtime_error(fmt::format("cannot write {}", folder.file("config.toml").string()));
  }
  RunOutput out(folder, c.resolved_toml);
  out.h5().set_attribute("/", "case_file", c.source);
  SuspensionOutput writer(out, c);
  if (o.log)
    print_setup(*o.log, c, s, folder.path());

  auto& timers = s.timers();
  const auto t_output = timers.add("output");
  const double cells = double(s.lattice().cells());
  const char* time_unit = c.units ? "s" : "steps";
  Progress progress(o.log, c.run.steps, cells, c.run.progress_interval_s);
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  FlatJson json;
  json.set("case", c.source);
  json.set("output", folder.path().string());
  json.set("nx", c.suspension.lattice.size[0]);
  json.set("ny", c.suspension.lattice.size[1]);
  json.set("nz", c.suspension.lattice.size[2]);
  json.set("cells", static_cast<long long>(s.lattice().cells()));
  json.set("n_spheres", static_cast<long long>(s.spheres().size()));
  json.set("tau", c.suspension.lattice.collision.tau);
  json.set("nu", s.fluid_viscosity());
  if (c.units)
    c.units->to_json(json);

  IntervalStats stats;
  FluidState fluid;
  const long long last = c.run.steps;
  auto output = [&] {
    auto scope = timers.scope(t_output);
    const long long step = s.time();
    const bool spheres_due = due(step, c.run.output_interval, last);
    const bool slice_due = c.run.slice_interval > 0 && due(step, c.run.slice_interval, last);
    const bool fields_due = c.run.field_interval > 0 && due(step, c.run.field_interval, last);
    if (!(spheres_due || slice_due || fields_due))
      return;
    fluid = writer.measure_fluid(s);
    if (spheres_due) {
      writer.write_spheres(s);
      writer.write_global(s, stats, fluid);
      stats.reset();
    }
    if (slice_due)
      writer.write_slice(s);
    if (fields_due)
      writer.write_fields(s);
    out.flush();
  };

  double wall_total = 0;
  auto finish_json = [&](const char* status) {
    const double w = wall_total = wall();
    json.set("status", status);
    json.set("steps", s.time());
    json.set("wall_s", w);
    json.set("mlups", w > 0 ? cells * double(s.time()) / w / 1e6 : 0.0);
    timers.to_json(json, w);
    json.set("fluid_kinetic_energy", fluid.kinetic_energy);
    json.set("fluid_mass", fluid.mass);
    json.set("fluid_max_speed", fluid.max_speed);
    json.set("no_slip_max", s.last_report().no_slip.max);
    json.set("no_slip_rms", s.last_report().no_slip.rms);
    json.set("sphere_kinetic_energy", particles::kinetic_energy(s.spheres()));
    json.set("markers", static_cast<long long>(s.marker_count()));
    add_sphere_figures(json, s, c.units);
  };

  try {
    output();
    while (s.time() < c.run.steps) {
      try {
        stats.add(s.step());
      } catch (const NumericalError&) {
        throw;
      } catch (const InputError&) {
        throw;
      } catch (const std::runtime_error& e) {
        // The event scheme gives up (e.g. an event budget exceeded): a runaway state, not a bug.
        throw NumericalError(fmt::format("at step {}: {}", s.time(), e.what()));
      }
      output();
      progress.update(s.time(), c.units ? c.units->time_si(double(s.time())) : double(s.time()), time_unit);
    }
  } catch (const NumericalError& e) {
    finish_json("numerical_failure");
    json.set("error", e.what());
    out.flush();
    out.write_summary(json);
    if (!o.json.empty())
      json.write(o.json);
    throw;
  }
  progress.finish(s.time(), c.units ? c.units->time_si(double(s.time())) : double(s.time()), time_unit);
  finish_json("ok");
  out.flush();
  out.write_summary(json);
  if (!o.json.empty())
    json.write(o.json);
  if (o.log) {
    timers.print(*o.log, wall_total);
    *o.log << fmt::format("wrote {}/{{run.h5, run.xdmf, summary.json, config.toml}}\n",
                          folder.path().string());
  }
  return json;
}

} // namespace lbmix::coupling
