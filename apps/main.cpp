// The `lbmix` command: one subcommand per file (design.md), exit codes 0 / 2 (bad input) / 3
// (numerical failure).
#include "coupling/errors.hpp"
#include "coupling/io/h5.hpp"
#include "coupling/version.hpp"
#include "subcommands.hpp"

#include <fmt/format.h>
#include <iostream>
#include <stdexcept>

int main(int argc, char** argv) {
  lbmix::coupling::h5_no_cleanup_at_exit();
  CLI::App app{"lbmix: particle-resolved simulation of dense solid-liquid suspensions\n"
               "(lattice Boltzmann + immersed boundaries + hard-sphere collisions and lubrication)"};
  app.set_version_flag("--version", lbmix::coupling::version_string(), "Print the version and exit");
  app.require_subcommand(1);
  lbmix::apps::Action action;
  lbmix::apps::register_bench(app, action);
  lbmix::apps::register_calibrate(app, action);
  lbmix::apps::register_run(app, action);
  lbmix::apps::register_settle(app, action);
  lbmix::apps::register_tank(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (!action)
    return 2;
  try {
    return action();
  } catch (const std::invalid_argument& e) { // bad option values caught by a library's checks
    std::cerr << "lbmix: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "lbmix: error: " << e.what() << "\n";
    return lbmix::coupling::exit_code_for(e);
  }
}
