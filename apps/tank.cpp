// `lbmix tank PRESET|CASE.toml`: the stirred tank of Derksen (2012), the main job
// (coupling/scenarios/tank.hpp): a preset (base, theta6 .. theta96, bidensity, bisize, demo) or a
// case file that may start from one (`[tank] preset = "..."`) and override any key; --set overrides
// a key of either; --resume DIR continues a run from its checkpoint; --revolutions R sets the run
// length (and extends a resumed run).
#include "coupling/scenarios/tank.hpp"
#include "coupling/errors.hpp"
#include "subcommands.hpp"

#include <fmt/format.h>
#include <iostream>

namespace lbmix::apps {

namespace {
struct TankOptions {
  std::string what = "demo";
  std::string output;
  std::string resume;
  bool overwrite = false;
  double revolutions = 0;
  int threads = 0;
  std::string json;
  std::vector<std::string> set;
  bool quiet = false;
};
} // namespace

void register_tank(CLI::App& app, Action& action) {
  static TankOptions o;
  auto* c = app.add_subcommand("tank", "The stirred tank of Derksen (2012): a preset or a case file (keys in "
                                       "validation/tank/reference.toml)");
  c->add_option(
       "case", o.what,
       "Preset (base, theta6, theta12, theta48, theta96, bidensity, bisize, demo) or case file (TOML)")
      ->capture_default_str();
  c->add_option("--output,-o", o.output, "Output folder (default: out/tank_<preset or case file stem>)");
  c->add_option("--resume", o.resume, "Continue the run in this output folder from its checkpoint");
  c->add_flag("--overwrite", o.overwrite,
              "Replace an earlier run's results (kept in previous_run/ until this completes)");
  c->add_option("--revolutions", o.revolutions, "Run length in impeller revolutions (0: the case's)")
      ->capture_default_str();
  c->add_option("--threads", o.threads, "OpenMP threads (0: default)")->capture_default_str();
  c->add_option("--json", o.json, "Also write the summary figures (summary.json) to this file");
  c->add_option("--set", o.set,
                "Override a key, KEY=VALUE in TOML syntax (e.g. --set run.steps=20); repeatable")
      ->allow_extra_args(false);
  c->add_flag("--quiet,-q", o.quiet, "No start-up lines, progress or timer table");
  c->callback([&action] {
    action = [] {
      check_json_path(o.json);
      apply_threads(o.threads);
      if (!(o.revolutions >= 0 && o.revolutions <= 1e6))
        throw coupling::InputError(
            fmt::format("--revolutions = {}; accepted: (0, 1e6] (0: the case's)", o.revolutions));
      // As the override tank.revolutions=R, so that the resolved case (config.toml, run.h5's config)
      // holds the length the run has, and a resume from its config.toml carries on to it.
      auto set = o.set;
      if (o.revolutions > 0)
        set.push_back(fmt::format("tank.revolutions={}", o.revolutions));
      const auto cfg = coupling::read_tank(o.what, set);
      coupling::TankRunOptions ro;
      if (!o.resume.empty() && !o.output.empty() && o.output != o.resume)
        throw coupling::InputError(fmt::format(
            "--resume {} and --output {}: a resumed run writes into its own folder", o.resume, o.output));
      if (!o.resume.empty() && o.overwrite)
        throw coupling::InputError("--resume and --overwrite: choose one (continue the run, or replace it)");
      const std::string stem = std::filesystem::path(o.what).stem().string();
      ro.output = !o.resume.empty()  ? std::filesystem::path(o.resume)
                  : o.output.empty() ? std::filesystem::path("out") / ("tank_" + stem)
                                     : std::filesystem::path(o.output);
      check_json_outside(o.json, ro.output);
      ro.resume = !o.resume.empty();
      ro.overwrite = o.overwrite;
      ro.log = o.quiet ? nullptr : &std::cout;
      ro.json = o.json;
      const auto r = coupling::run_tank(cfg, ro);
      return exit_code_for(r.run);
    };
  });
}

} // namespace lbmix::apps
