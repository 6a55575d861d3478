// `lbmix calibrate`: the input radius a_g that gives a hydrodynamic radius A (Ladd 1994, the
// paper's calibration against the Sangani-Acrivos simple-cubic drag).
#include "coupling/errors.hpp"
#include "coupling/io/flat_json.hpp"
#include "coupling/scenarios/calibration.hpp"
#include "subcommands.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <iostream>
#include <omp.h>

namespace lbmix::apps {

namespace {
struct CalibrateOptions {
  double radius = 6.0;
  double nu = 0.003;
  int box = 0;
  std::string collision = "trt";
  std::string kernel = "roma3";
  double spacing = 0.7;
  int iterations = 3;
  double reynolds = 0.05;
  double tolerance = 1e-5;
  bool no_check = false;
  int threads = 0;
  std::string json;
};
} // namespace

void register_calibrate(CLI::App& app, Action& action) {
  static CalibrateOptions o;
  auto* c =
      app.add_subcommand("calibrate", "Input radius a_g giving hydrodynamic radius A (fixed sphere in a "
                                      "periodic box, creeping flow, Sangani-Acrivos drag)");
  c->add_option("--radius", o.radius, "Target hydrodynamic radius A [lattice spacings]")
      ->capture_default_str();
  c->add_option("--nu", o.nu, "Kinematic viscosity [lattice units], tau = 3 nu + 1/2")->capture_default_str();
  c->add_option("--box", o.box,
                "Periodic box edge N [cells]; 0: 4 A rounded (chi = 2A/N = 0.5), at least 2 A + 4 and 8")
      ->capture_default_str();
  add_method_options(c, o.collision, o.kernel);
  c->add_option("--marker-spacing", o.spacing, "IB marker spacing [lattice spacings]")->capture_default_str();
  c->add_option("--ib-iterations", o.iterations, "Multi-direct forcing sweeps per step")
      ->capture_default_str();
  c->add_option("--reynolds", o.reynolds, "Particle Reynolds number U 2A/nu of the creeping flow")
      ->capture_default_str();
  c->add_option("--tolerance", o.tolerance, "Steady-state tolerance (relative change of U)")
      ->capture_default_str();
  c->add_flag("--no-check", o.no_check, "Skip the drag check at two other box sizes");
  c->add_option("--threads", o.threads, "OpenMP threads (0: default)")->capture_default_str();
  c->add_option("--json", o.json, "Write the figures to this JSON file");
  c->callback([&action] {
    action = [] {
      check_json_path(o.json);
      apply_threads(o.threads);
      if (!(o.nu > 0.0 && o.nu <= 1.0))
        throw coupling::InputError(fmt::format("--nu = {}; accepted: (0, 1] lattice units", o.nu));
      if (!(o.radius >= 2.0 && o.radius <= 40.0))
        throw coupling::InputError(
            fmt::format("--radius = {}; accepted: [2, 40] lattice spacings", o.radius));
      // A box fits a sphere of radius A where 2A < box - 4 (calibrate); the default boxes are
      // raised to the smallest such (for A = 2: 9 cells, not 4A = 8).
      const int fit = coupling::smallest_calibration_box(o.radius);
      auto fitting = [&](double edge_over_radius) {
        return coupling::calibration_box(o.radius, edge_over_radius);
      };
      if (o.box != 0 && !(o.box >= fit && o.box <= 512))
        throw coupling::InputError(
            fmt::format("--box = {}; accepted: 0 (the default, {} cells here) or {} to "
                        "512 cells for --radius {} (2 A < box - 4)",
                        o.box, fitting(4), fit, o.radius));
      if (!(o.reynolds > 0.0 && o.reynolds <= 1.0))
        throw coupling::InputError(fmt::format(
            "--reynolds = {}; accepted: (0, 1] (a creeping flow: the drag is Stokes' only for Re << 1)",
            o.reynolds));
      if (!(o.tolerance > 0.0 && o.tolerance <= 1e-2))
        throw coupling::InputError(
            fmt::format("--tolerance = {}; accepted: (0, 0.01] (relative change of U)", o.tolerance));
      if (!(o.spacing >= 0.1 && o.spacing <= 2.0))
        throw coupling::InputError(
            fmt::format("--marker-spacing = {}; accepted: [0.1, 2] lattice spacings", o.spacing));
      if (!(o.iterations >= 1 && o.iterations <= 50))
        throw coupling::InputError(fmt::format("--ib-iterations = {}; accepted: 1 to 50", o.iterations));
      coupling::CalibrationConfig cfg;
      cfg.target_radius = o.radius;
      cfg.run.box = o.box > 0 ? o.box : fitting(4);
      cfg.run.nu = o.nu;
      cfg.run.collision = lbm::collision_from_string(o.collision);
      cfg.run.kernel = ibm::parse_kernel(o.kernel);
      cfg.run.marker_spacing = o.spacing;
      cfg.run.forcing_iterations = o.iterations;
      cfg.run.particle_reynolds = o.reynolds;
      cfg.run.tolerance = o.tolerance;
      cfg.run.input_radius = 0;
      cfg.run.log = &std::cout;
      if (!o.no_check) {
        cfg.check_boxes = {fitting(3), fitting(5)};
        if (cfg.check_boxes[0] == cfg.check_boxes[1])
          cfg.check_boxes.pop_back();
      }
      fmt::print("lbmix calibrate: A = {}, nu = {} (tau = {:.5f}), box {}, {}, kernel {}\n", o.radius, o.nu,
                 lbm::tau_from_viscosity(o.nu), cfg.run.box, o.collision, o.kernel);
      const auto r = coupling::calibrate(cfg);
      std::vector<std::pair<std::string, double>> figs = {
          {"input_radius", r.input_radius},
          {"hydrodynamic_radius", r.hydrodynamic_radius},
          {"radius_offset", r.hydrodynamic_radius - r.input_radius},
          {"nu", o.nu},
          {"tau", lbm::tau_from_viscosity(o.nu)},
          {"box", double(cfg.run.box)},
          {"iterations", double(r.iterations)}};
      for (std::size_t k = 0; k < r.check_boxes.size(); ++k) {
        const std::string b = std::to_string(r.check_boxes[k]);
        figs.emplace_back("check_box_" + b + "_k", r.check_k[k]);
        figs.emplace_back("check_box_" + b + "_k_sangani_acrivos", r.check_k_sa[k]);
        figs.emplace_back("check_box_" + b + "_rel_error", r.check_rel_error[k]);
      }
      if (!r.check_boxes.empty())
        figs.emplace_back("sa_drag_rel_error_max", r.sa_drag_rel_error_max);
      figs.emplace_back("wall_s", r.wall_s);
      report_figures("lbmix calibrate", figs, o.json,
                     {{"subcommand", "calibrate"}, {"collision", o.collision}, {"kernel", o.kernel}});
      return 0;
    };
  });
}

} // namespace lbmix::apps
