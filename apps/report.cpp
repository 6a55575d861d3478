#include "coupling/errors.hpp"
#include "coupling/io/flat_json.hpp"
#include "coupling/io/output_folder.hpp"
#include "subcommands.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

namespace lbmix::apps {

void check_json_path(const std::string& path) {
  if (path.empty())
    return;
  namespace fs = std::filesystem;
  const fs::path parent = fs::absolute(fs::path(path)).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec))
    throw coupling::InputError(fmt::format("--json {}: folder '{}' does not exist", path, parent.string()));
  if (fs::is_directory(fs::path(path), ec))
    throw coupling::InputError(fmt::format("--json {}: is a folder; accepted: a file path", path));
  // Tried by opening it as the run's end will (permissions, read-only file systems, quotas), so that
  // a long run is not lost to a typo; a file created only for the test is removed again.
  const bool existed = fs::exists(fs::path(path), ec);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0)
    throw coupling::InputError(fmt::format("--json {}: cannot be written ({})", path, std::strerror(errno)));
  ::close(fd);
  if (!existed)
    fs::remove(fs::path(path), ec);
}

void check_json_outside(const std::string& path, const std::filesystem::path& output) {
  if (path.empty())
    return;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path j = fs::weakly_canonical(fs::absolute(fs::path(path)), ec);
  const fs::path out = fs::weakly_canonical(fs::absolute(output), ec);
  const fs::path rel = j.lexically_relative(out);
  if (rel.empty() || *rel.begin() == "..")
    return;
  const fs::path first = *rel.begin();
  if (coupling::OutputFolder::is_run_file(first) || first == "previous_run")
    throw coupling::InputError(
        fmt::format("--json {}: is the run's own '{}' in its output folder '{}'; accepted: a file outside "
                    "the folder, or one the run does not write (run.h5, summary.json, config.toml, "
                    "checkpoint.h5, *.xdmf, fields/, figures/, previous_run/)",
                    path, first.string(), output.string()));
}

void add_method_options(CLI::App* c, std::string& collision, std::string& kernel) {
  c->add_option("--collision", collision, "Collision operator")
      ->check(CLI::IsMember({"bgk", "trt", "mrt"}))
      ->capture_default_str();
  c->add_option("--kernel", kernel, "IB delta kernel")
      ->check(CLI::IsMember({"roma3", "peskin4", "cosine4", "linear2"}))
      ->capture_default_str();
}

void apply_threads(int threads) {
  // An upper bound as bench's: 100 000 threads crashed the OpenMP runtime (exit 139).
  if (threads < 0 || threads > 4096)
    throw coupling::InputError(fmt::format("--threads = {}; accepted: 0 (default) to 4096", threads));
  if (threads > 0) {
    const int cores = omp_get_num_procs();
    if (threads > cores)
      fmt::print(
          stderr,
          "lbmix: warning: --threads {} is more than the {} cores of this machine; the threads will share "
          "them and every parallel region waits for the slowest (expect a run many times slower)\n",
          threads, cores);
    omp_set_num_threads(threads);
  }
}

int exit_code_for(const coupling::RunResult& r) {
  switch (r.status) {
  case coupling::RunStatus::Completed:
  case coupling::RunStatus::Stopped:
    return 0;
  case coupling::RunStatus::Failed:
    fmt::print(stderr, "lbmix: numerical failure: {}\n", r.message);
    return 3;
  case coupling::RunStatus::Interrupted:
    return 128 + r.signal;
  case coupling::RunStatus::OutputFailed:
    fmt::print(stderr, "lbmix: error: {}\n", r.message);
    return 1;
  }
  return 1;
}

void report_figures(const std::string& title, const std::vector<std::pair<std::string, double>>& figures,
                    const std::string& json_path,
                    const std::vector<std::pair<std::string, std::string>>& extra) {
  std::size_t width = 8;
  for (const auto& [k, v] : figures)
    width = std::max(width, k.size());
  fmt::print("\n{}\n{}\n", title, std::string(width + 16, '-'));
  for (const auto& [k, v] : extra)
    fmt::print("{:<{}}  {}\n", k, width, v);
  for (const auto& [k, v] : figures)
    fmt::print("{:<{}}  {:>14.6g}\n", k, width, v);
  if (json_path.empty())
    return;
  coupling::FlatJson json;
  for (const auto& [k, v] : extra)
    json.set(k, v);
  for (const auto& [k, v] : figures)
    json.set(k, v);
  json.write(json_path);
  fmt::print("figures written to {}\n", json_path);
}

} // namespace lbmix::apps
