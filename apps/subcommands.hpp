#pragma once
// Each subcommand lives in its own file and registers itself on the command line here. The
// registered callback runs after parsing and returns the process exit code (design.md: 0 success,
// 2 bad input, 3 numerical failure).
#include "coupling/run/driver.hpp"

#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::apps {

using Action = std::function<int()>;

void register_bench(CLI::App& app, Action& action);
void register_calibrate(CLI::App& app, Action& action);
void register_run(CLI::App& app, Action& action);
void register_settle(CLI::App& app, Action& action);
void register_tank(CLI::App& app, Action& action);

// Checks before a run that `path` (if not empty) can be written: its folder exists and is
// writable. Throws coupling::InputError naming the option and the path otherwise (exit 2), so that
// a long run is not lost to a typo in --json.
void check_json_path(const std::string& path);
// And that it is not a file the run writes in its output folder (run.h5, summary.json,
// config.toml, checkpoint.h5, the XDMF files, fields/, figures/, previous_run/): --json run.h5 replaced the
// results by the JSON text.
void check_json_outside(const std::string& path, const std::filesystem::path& output);

// --collision and --kernel, the method options shared by the coupled subcommands (the names are
// parsed by lbm::collision_from_string and ibm::parse_kernel when the action runs).
void add_method_options(CLI::App* c, std::string& collision, std::string& kernel);

// --threads N: N > 0 sets the OpenMP thread count, 0 keeps the default; negative is bad input.
// More threads than the machine's cores is accepted with a warning (they share the cores and every
// parallel region waits for the slowest: many times slower).
void apply_threads(int threads);

// The exit code of a finished run: 0 completed (or stopped by a converged observer), 3 numerical
// failure, 128 + the signal for a run interrupted by SIGINT/SIGTERM (after its checkpoint).
int exit_code_for(const coupling::RunResult& r);

// Prints figures as an aligned two-column table and, if json_path is not empty, writes them as a
// flat JSON object (keys as given) together with `extra` string entries.
void report_figures(const std::string& title, const std::vector<std::pair<std::string, double>>& figures,
                    const std::string& json_path,
                    const std::vector<std::pair<std::string, std::string>>& extra = {});

} // namespace lbmix::apps
