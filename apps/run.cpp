// `lbmix run CASE.toml`: a box with per-face boundaries (periodic, no-slip or moving walls), a
// fluid body force, gravity, and free, fixed or driven spheres, all from one checked TOML case
// (coupling/case_config.hpp; every key in validation/cases/reference.toml). The case is read and
// checked completely, and the state built, before the output folder is created, so a bad input
// (exit 2) never touches an earlier result. --resume DIR continues the run in DIR from its
// checkpoint to run.steps (which --set run.steps=N may raise), appending to the same output.
#include "coupling/errors.hpp"
#include "coupling/scenarios/box.hpp"
#include "coupling/scenarios/case_config.hpp"
#include "subcommands.hpp"

#include <fmt/format.h>
#include <iostream>
#include <omp.h>

namespace lbmix::apps {

namespace {
struct RunOptions {
  std::string case_file;
  std::string output;
  bool overwrite = false;
  std::string resume;
  int threads = 0;
  std::string json;
  std::vector<std::string> set;
  bool quiet = false;
};
} // namespace

void register_run(CLI::App& app, Action& action) {
  static RunOptions o;
  auto* c =
      app.add_subcommand("run", "Run a case file: box with periodic/wall/moving-wall faces, body force, "
                                "gravity, free/fixed/driven spheres (lattice units; keys in "
                                "validation/cases/reference.toml)");
  c->add_option("case", o.case_file, "Case file (TOML)")->required();
  c->add_option("--output,-o", o.output, "Output folder (default: out/<case file stem>)");
  c->add_flag("--overwrite", o.overwrite,
              "Replace the run's files in an existing non-empty output folder (other files are kept)");
  c->add_option(
      "--resume", o.resume,
      "Continue the run in this output folder from its checkpoint.h5 to run.steps (the case must be "
      "the same; --set run.steps=N may raise the target)");
  c->add_option("--threads", o.threads, "OpenMP threads (0: default)")->capture_default_str();
  c->add_option("--json", o.json, "Also write the summary figures (summary.json) to this file");
  c->add_option("--set", o.set,
                "Override a case key, KEY=VALUE in TOML syntax (e.g. --set run.steps=200); repeatable")
      ->allow_extra_args(false); // one KEY=VALUE per --set, so the case file is never taken as one
  c->add_flag("--quiet,-q", o.quiet, "No start-up lines, progress or timer table");
  c->callback([&action] {
    action = [] {
      check_json_path(o.json);
      apply_threads(o.threads);
      // Everything is read and checked here: InputError (exit 2) before anything is written.
      const auto cfg = coupling::read_case_file(o.case_file, o.set);
      coupling::RunCaseOptions ro;
      if (!o.resume.empty() && !o.output.empty() && o.output != o.resume)
        throw coupling::InputError(fmt::format(
            "--resume {} and --output {}: a resumed run writes into its own folder", o.resume, o.output));
      if (!o.resume.empty() && o.overwrite)
        throw coupling::InputError("--resume and --overwrite: choose one (continue the run, or replace it)");
      ro.output = !o.resume.empty() ? std::filesystem::path(o.resume)
                  : o.output.empty()
                      ? std::filesystem::path("out") / std::filesystem::path(o.case_file).stem()
                      : std::filesystem::path(o.output);
      check_json_outside(o.json, ro.output);
      ro.resume = !o.resume.empty();
      ro.overwrite = o.overwrite;
      ro.log = o.quiet ? nullptr : &std::cout;
      ro.json = o.json;
      const auto r = coupling::run_case(cfg, ro);
      return exit_code_for(r.run);
    };
  });
}

} // namespace lbmix::apps
