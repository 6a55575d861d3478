#include "coupling/scenarios/box.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/output.hpp"
#include "coupling/run/output_observer.hpp"
#include "coupling/scenarios/radius_calibration.hpp"
#include "coupling/step/stages.hpp"

#include "ibm/sphere_surface.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <map>

namespace lbmix::coupling {

namespace {

void add_sphere_figures(FlatJson& json, const SystemState& s, const std::optional<Units>& units) {
  const auto& sp = s.spheres;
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
      json.set(p + "f" + "xyz"[k], s.ib_force[i][k]);
    for (int k = 0; k < 3; ++k)
      json.set(p + "t" + "xyz"[k], s.ib_torque[i][k]);
    if (units)
      for (int k = 0; k < 3; ++k)
        json.set(p + "u" + "xyz"[k] + "_m_s", units->velocity_si(sp.velocity[i][k]));
  }
}

void print_setup(std::ostream& os, const CaseConfig& c, const SystemState& s,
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
  os << fmt::format("  fluid {} tau = {} (nu = {:.6g}), body force [{}, {}, {}]; {} spheres, {} markers\n",
                    lbm::to_string(lc.collision.kind), lc.collision.tau, s.viscosity(),
                    c.suspension.body_force[0], c.suspension.body_force[1], c.suspension.body_force[2],
                    s.spheres.size(), s.bodies.marker_count());
  os << fmt::format(
      "  {} steps; output every {}, slice every {}, 3-D fields every {}; checkpoint every {} steps / "
      "{} s; into {}\n",
      c.run.steps, c.run.output_interval, c.run.slice_interval, c.run.field_interval,
      c.run.checkpoint_interval, c.run.checkpoint_wall_interval_s, out.string());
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

void complete_case(CaseConfig& c, std::ostream* log) {
  auto& sc = c.suspension;
  if (sc.lubrication_reference_radius <= 0.0 && !c.spheres.empty()) {
    double a0 = c.spheres.front().radius;
    for (const auto& s : c.spheres)
      a0 = std::min(a0, s.radius);
    sc.lubrication_reference_radius = a0; // the paper: s0 = 0.2 a0, s1 = 2e-4 a0 for every pair
  }
  std::map<double, double> calibrated;
  for (auto& s : c.spheres) {
    if (s.input_radius > 0.0)
      continue;
    auto it = calibrated.find(s.radius);
    if (it == calibrated.end()) {
      RadiusCalibrationKey key;
      key.radius = s.radius;
      key.nu = lbm::viscosity_from_tau(sc.lattice.collision.tau);
      key.kernel = sc.kernel;
      key.marker_spacing = sc.marker_spacing;
      key.forcing_iterations = sc.forcing_iterations;
      key.collision = sc.lattice.collision.kind;
      it = calibrated.emplace(s.radius, calibrated_input_radius(key, log)).first;
    }
    s.input_radius = it->second;
  }
}

namespace {
// config.toml: the resolved case, written beside and renamed over the old one (a run killed
// meanwhile leaves the old file or the new one, never a part).
void write_config(const OutputFolder& folder, const std::string& resolved_toml) {
  const auto path = folder.file("config.toml"), tmp = folder.file(".config.toml.tmp");
  {
    std::ofstream cfg(tmp);
    cfg << resolved_toml;
    cfg.close();
    if (!cfg)
      throw OutputError(fmt::format("cannot write {}", tmp.string()));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec)
    throw OutputError(fmt::format("cannot write {}: {}", path.string(), ec.message()));
}
} // namespace

RunFolder open_run_folder(const std::filesystem::path& dir, bool resume, bool overwrite,
                          const std::string& identity, const std::string& resolved_toml, long long steps,
                          std::optional<Units> units,
                          const std::vector<std::pair<std::string, std::string>>& attributes,
                          const std::function<std::string(long long)>& beyond) {
  RunFolder rf;
  rf.checkpoint = dir / "checkpoint.h5";
  if (resume) {
    rf.folder.emplace(OutputFolder::open_existing(dir));
    // Check the checkpoint before anything in the folder changes.
    const long long ck_step = inspect_checkpoint(rf.checkpoint, identity, case_identity);
    if (ck_step > steps)
      throw InputError(beyond(ck_step));
    rf.out = RunOutput::resume(*rf.folder, units, ck_step);
    // The continuation's case (its steps may be raised), in run.h5 and in config.toml: a later
    // --resume from config.toml then carries on to the same target.
    rf.out->set_attribute("/", "config", resolved_toml);
    write_config(*rf.folder, resolved_toml);
    return rf;
  }
  rf.folder.emplace(OutputFolder::create(dir, overwrite));
  write_config(*rf.folder, resolved_toml);
  rf.out = RunOutput::create(*rf.folder, units, attributes);
  return rf;
}

OutputIntervals output_intervals(const RunControl& run) {
  OutputIntervals iv;
  iv.output_interval = run.output_interval;
  iv.slice_interval = run.slice_interval;
  iv.field_interval = run.field_interval;
  iv.slice_axis = run.slice_axis;
  iv.slice_index = run.slice_index;
  iv.sphere_series_max = run.sphere_series_max;
  return iv;
}

DriverConfig driver_config(const RunControl& run, const std::filesystem::path& checkpoint,
                           const std::string& identity, std::ostream* log) {
  DriverConfig dc;
  dc.steps = run.steps;
  dc.checkpoint = checkpoint;
  dc.checkpoint_interval = run.checkpoint_interval;
  dc.checkpoint_wall_interval_s = run.checkpoint_wall_interval_s;
  dc.identity = identity;
  dc.normalise_identity = case_identity; // (idempotent: an identity's own identity is itself)
  dc.check_interval = run.check_interval;
  dc.max_fluid_speed = run.max_fluid_speed;
  dc.log = log;
  dc.progress_interval_s = run.progress_interval_s;
  return dc;
}

std::string prefetch_line(const lbm::Lattice<double>& lat) {
  const auto* t = lat.prefetch_tuner();
  if (t && (t->chosen(0) < 0 || t->chosen(1) < 0))
    return fmt::format("software prefetch of the fluid step: still tuning (its first round takes {} steps)\n",
                       lbm::PrefetchTuner::tuning_steps);
  return fmt::format("software prefetch of the fluid step: {} B at even time, {} B at odd time ({})\n",
                     lat.prefetch_bytes_chosen(0), lat.prefetch_bytes_chosen(1),
                     t ? "tuned from its timed steps" : "fixed by fluid.prefetch_bytes");
}

void add_timing_figures(FlatJson& json, const TimeStep& step, const RunDriver& driver, double cells,
                        const RunResult& r) {
  json.set("wall_s", r.wall_s);
  json.set("steps_run", r.steps_run);
  json.set("mlups", r.wall_s > 0 ? cells * double(r.steps_run) / r.wall_s / 1e6 : 0.0);
  // Both timer sets as fractions of the run's wall time (as the printed table has them); then the
  // totals of both together (each set's to_json wrote its own: the second overwrote the first's).
  const double wall = r.wall_s;
  step.timers().to_json(json, wall);
  driver.timers().to_json(json, wall);
  const double timed = step.timers().total_seconds() + driver.timers().total_seconds();
  json.set("time_other_s", std::max(0.0, wall - timed));
  json.set("time_total_s", wall > 0 ? wall : timed);
  for (const char* g : {"fluid", "ibm", "particles"})
    json.set(fmt::format("time_{}_s", g), step.group_seconds(g));
  json.set("step_wall_s", r.steps_run > 0 ? (step.timers().total_seconds()) / double(r.steps_run) : 0.0);
}

RunCaseResult run_case(const CaseConfig& c_in, const RunCaseOptions& o) {
  CaseConfig c = c_in;
  std::size_t markers = 0;
  for (const auto& sp : c.spheres)
    markers += std::size_t(ibm::sphere_marker_count(sp.radius, c.suspension.marker_spacing));
  check_memory(c.suspension, c.spheres.size(), markers); // before a calibration takes minutes
  complete_case(c, o.log);
  // 1. The state first: its checks (overlaps, lattice, memory) throw InputError before any output.
  SystemState state = make_state(c.suspension, c.spheres);
  TimeStep step = make_coupled_step(state);
  const std::string identity = case_identity(c.resolved_toml);

  // 2. The folder: a new one (refused if non-empty unless overwrite), or the run to continue.
  RunFolder rf = open_run_folder(
      o.output, o.resume, o.overwrite, identity, c.resolved_toml, c.run.steps, c.units,
      {{"config", c.resolved_toml}, {"case_file", c.source}}, [&](long long ck_step) {
        return fmt::format("--resume: the checkpoint is at step {}, beyond run.steps = {}; raise it with "
                           "--set run.steps=N",
                           ck_step, c.run.steps);
      });
  auto& folder = rf.folder;
  auto& out = rf.out;
  const auto& checkpoint_file = rf.checkpoint;

  OutputObserver writer(*out, output_intervals(c.run));
  DriverConfig dc = driver_config(c.run, checkpoint_file, identity, o.log);
  if (c.units) {
    const Units u = *c.units;
    dc.sim_time = [u](long long n) { return u.time_si(double(n)); };
    dc.time_unit.assign(1, 's'); // (assigning the literal trips GCC 12's -Wrestrict false positive)
  }
  RunDriver driver(state, step, dc);
  driver.add(writer);
  if (o.resume)
    driver.resume(checkpoint_file, true); // open_run_folder inspected it, checksums and all
  if (o.log) {
    print_setup(*o.log, c, state, folder->path());
    step.describe(*o.log);
    if (o.resume)
      *o.log << fmt::format("  resumed from {} at step {}\n", checkpoint_file.string(), state.step);
  }

  RunCaseResult res;
  res.run = driver.run();
  auto& json = res.summary;
  json.set("case", c.source);
  json.set("output", folder->path().string());
  json.set("status", std::string(to_string(res.run.status)));
  if (!res.run.message.empty())
    json.set("error", res.run.message);
  if (res.run.status == RunStatus::Interrupted)
    json.set("signal", res.run.signal);
  json.set("nx", c.suspension.lattice.size[0]);
  json.set("ny", c.suspension.lattice.size[1]);
  json.set("nz", c.suspension.lattice.size[2]);
  json.set("cells", static_cast<long long>(state.fluid->cells()));
  json.set("n_spheres", static_cast<long long>(state.spheres.size()));
  json.set("tau", c.suspension.lattice.collision.tau);
  json.set("nu", state.viscosity());
  if (c.units)
    c.units->to_json(json);
  json.set("steps", state.step);
  json.set("resumed", driver.resumed());
  add_timing_figures(json, step, driver, double(state.fluid->cells()), res.run);
  json.set("time_output_commit_s", out->commit_seconds());
  json.set("fluid_kinetic_energy", writer.fluid_kinetic_energy());
  json.set("fluid_mass", writer.fluid_mass());
  json.set("fluid_max_speed", writer.fluid_max_speed());
  json.set("no_slip_max", step.last_report().no_slip.max);
  json.set("no_slip_rms", step.last_report().no_slip.rms);
  json.set("sphere_kinetic_energy", particles::kinetic_energy(state.spheres));
  json.set("markers", static_cast<long long>(state.bodies.marker_count()));
  add_sphere_figures(json, state, c.units);
  try {
    out->write_summary(json);
    if (!o.json.empty())
      json.write(o.json);
  } catch (const std::exception& e) {
    if (res.run.status != RunStatus::OutputFailed) { // the first failure is the one to report
      res.run.status = RunStatus::OutputFailed;
      res.run.message = fmt::format("writing summary.json failed: {}", e.what());
    }
  }
  if (res.run.status == RunStatus::Completed)
    folder->discard_previous();
  if (o.log) {
    step.timers().print(*o.log, res.run.wall_s);
    *o.log << prefetch_line(*state.fluid);
    *o.log << fmt::format(
        "status {}; wrote {}/{{run.h5, *.xdmf, summary.json, config.toml, checkpoint.h5}}\n",
        to_string(res.run.status), folder->path().string());
    if (res.run.status == RunStatus::Interrupted)
      // The folder's config.toml: the case as this run resolved it, overrides included (the case
      // file with other --set values would be another case, or another length).
      *o.log << fmt::format("interrupted by signal {} at step {}; continue with: lbmix run {} --resume {}\n",
                            res.run.signal, state.step, folder->file("config.toml").string(),
                            folder->path().string());
  }
  return res;
}

} // namespace lbmix::coupling
