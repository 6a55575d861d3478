// `lbmix settle`: the single settling sphere of ten Cate et al. (2002), cases E1-E4.
#include "coupling/errors.hpp"
#include "coupling/io/flat_json.hpp"
#include "coupling/scenarios/settling.hpp"
#include "coupling/step/system_state.hpp"
#include "subcommands.hpp"

#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <omp.h>

namespace lbmix::apps {

namespace {
struct SettleOptions {
  coupling::SettlingConfig cfg;
  std::string collision = "trt";
  std::string kernel = "roma3";
  std::string lubrication; // empty: the default model
  double input_radius = 0;
  bool calibrate_flag = false;
  int threads = 0;
  std::string json;
};
} // namespace

void register_settle(CLI::App& app, Action& action) {
  static SettleOptions o;
  auto* c = app.add_subcommand("settle",
                               "Single sphere settling in a closed box (ten Cate et al. 2002, cases E1-E4)");
  c->add_option("--case", o.cfg.case_name, "Experiment")
      ->check(CLI::IsMember({"E1", "E2", "E3", "E4"}))
      ->capture_default_str();
  c->add_option("--diameter-cells", o.cfg.diameter_cells, "Sphere (hydrodynamic) diameter d/dx [cells]")
      ->capture_default_str();
  c->add_option("--u-lattice", o.cfg.u_lattice, "Lattice velocity of the terminal velocity u_inf (sets dt)")
      ->capture_default_str();
  c->add_option("--tau-max", o.cfg.tau_max, "Largest relaxation time allowed (a smaller dt below it)")
      ->capture_default_str();
  c->add_option("--input-radius", o.input_radius,
                "IB marker radius a_g [cells]; 0: a - radius-offset (calibrated offset)")
      ->capture_default_str();
  c->add_option("--radius-offset", o.cfg.radius_offset,
                "a - a_g [cells] instead of the calibration (default: a_g calibrated at the case's lattice "
                "viscosity, cached)");
  c->add_flag("--calibrate-radius", o.calibrate_flag,
              "Calibrate a_g at the case's lattice viscosity (the default)");
  add_method_options(c, o.collision, o.kernel);
  c->add_option("--ib-iterations", o.cfg.forcing_iterations, "Multi-direct forcing sweeps per step")
      ->capture_default_str();
  c->add_option("--restitution", o.cfg.restitution, "Restitution coefficient e of sphere-wall collisions")
      ->capture_default_str();
  c->add_option("--friction", o.cfg.friction, "Friction coefficient mu")->capture_default_str();
  c->add_option("--lubrication", o.lubrication,
                "Near-contact model at the floor: exact (exact solutions minus the resolved part) or paper "
                "(Eq. 4); default: the case default (particles.lubrication_model)")
      ->check(CLI::IsMember({"exact", "paper"}));
  c->add_option("--end-time", o.cfg.end_time_s, "Simulated time [s]; 0: the case default")
      ->capture_default_str();
  c->add_option("--threads", o.threads, "OpenMP threads (0: default)")->capture_default_str();
  c->add_option("--json", o.json,
                "Write the figures and the time series (t_s, gap_m, u_m_s) to this JSON file");
  c->callback([&action] {
    action = [] {
      check_json_path(o.json);
      apply_threads(o.threads);
      if (o.input_radius < 0)
        throw coupling::InputError(
            fmt::format("--input-radius = {}; accepted: > 0 or 0 (default)", o.input_radius));
      if (!(o.cfg.restitution >= 0 && o.cfg.restitution <= 1))
        throw coupling::InputError(fmt::format("--restitution = {}; accepted: [0, 1]", o.cfg.restitution));
      if (!(o.cfg.friction >= 0))
        throw coupling::InputError(fmt::format("--friction = {}; accepted: >= 0", o.cfg.friction));
      if (!(o.cfg.tau_max > 0.5 && o.cfg.tau_max <= 30.0))
        throw coupling::InputError(fmt::format("--tau-max = {}; accepted: (0.5, 30]", o.cfg.tau_max));
      if (!(o.cfg.end_time_s >= 0.0 && std::isfinite(o.cfg.end_time_s)))
        throw coupling::InputError(
            fmt::format("--end-time = {} s; accepted: > 0, or 0 (the case default)", o.cfg.end_time_s));
      if (!(o.cfg.forcing_iterations >= 1 && o.cfg.forcing_iterations <= 50))
        throw coupling::InputError(
            fmt::format("--ib-iterations = {}; accepted: 1 to 50", o.cfg.forcing_iterations));
      if (o.cfg.radius_offset && !(*o.cfg.radius_offset > -2.0 && *o.cfg.radius_offset < 2.0))
        throw coupling::InputError(
            fmt::format("--radius-offset = {} cells; accepted: (-2, 2)", *o.cfg.radius_offset));
      if (o.input_radius > 0)
        o.cfg.input_radius = o.input_radius;
      o.cfg.collision = lbm::collision_from_string(o.collision);
      o.cfg.kernel = ibm::parse_kernel(o.kernel);
      if (!o.lubrication.empty())
        o.cfg.lubrication_model = o.lubrication == "paper" ? particles::LubricationModel::Paper
                                                           : particles::LubricationModel::Exact;
      o.cfg.log = &std::cout;
      const auto r = coupling::run_settling(o.cfg);
      std::vector<std::pair<std::string, double>> figs = {{"u_max_m_s", r.u_max_m_s},
                                                          {"u_max_experiment_m_s", r.u_max_experiment_m_s},
                                                          {"u_max_rel_error", r.u_max_rel_error},
                                                          {"t_u_max_s", r.t_u_max_s},
                                                          {"Re", r.reynolds},
                                                          {"St", r.stokes},
                                                          {"Re_simulated", r.reynolds_simulated},
                                                          {"min_gap_m", r.min_gap_m},
                                                          {"final_gap_m", r.final_gap_m},
                                                          {"final_u_m_s", r.final_u_m_s},
                                                          {"max_rebound_m_s", r.max_rebound_m_s},
                                                          {"diameter_cells", o.cfg.diameter_cells},
                                                          {"radius_cells", r.radius},
                                                          {"input_radius_cells", r.input_radius},
                                                          {"dx_m", r.dx_m},
                                                          {"dt_s", r.dt_s},
                                                          {"tau", r.tau},
                                                          {"nu_lattice", r.nu_lattice},
                                                          {"cells_x", double(r.cells[0])},
                                                          {"cells_y", double(r.cells[1])},
                                                          {"cells_z", double(r.cells[2])},
                                                          {"steps", double(r.steps)},
                                                          {"mlups", r.mlups},
                                                          {"time_fluid_s", r.time_fluid_s},
                                                          {"time_ibm_s", r.time_ibm_s},
                                                          {"time_particles_s", r.time_particles_s},
                                                          {"wall_s", r.wall_s}};
      report_figures(fmt::format("lbmix settle --case {}", r.case_name), figs, "", {{"case", r.case_name}});
      if (!o.json.empty()) {
        coupling::FlatJson j;
        j.set("subcommand", "settle");
        j.set("case", r.case_name);
        j.set("collision", o.collision);
        j.set("kernel", o.kernel);
        const auto model = o.cfg.lubrication_model.value_or(coupling::SuspensionConfig{}.lubrication_model);
        j.set("lubrication", model == particles::LubricationModel::Paper ? "paper" : "exact");
        for (const auto& [k, v] : figs)
          j.set(k, v);
        j.set("t_s", r.t_s);
        j.set("gap_m", r.gap_m);
        j.set("u_m_s", r.u_m_s);
        j.write(o.json);
        fmt::print("figures and time series written to {}\n", o.json);
      }
      return 0;
    };
  });
}

} // namespace lbmix::apps
