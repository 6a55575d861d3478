#include "coupling/io/output_folder.hpp"

#include "coupling/errors.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <string>
#include <sys/file.h>
#include <unistd.h>
#include <vector>

namespace lbmix::coupling {

namespace fs = std::filesystem;

namespace {
constexpr const char* kLock = ".lbmix.lock";
constexpr const char* kPrevious = "previous_run";
} // namespace

struct OutputFolder::Lock {
  int fd = -1;
  ~Lock() {
    if (fd >= 0)
      ::close(fd); // releases the flock
  }
};

bool OutputFolder::is_run_file(const fs::path& name) {
  const std::string n = name.filename().string();
  return n == "run.h5" || n == ".run.h5.shadow" || n == ".run.h5.previous" || n == "summary.json" ||
         n == "config.toml" || n == ".config.toml.tmp" || n == "checkpoint.h5" || n == "fields" ||
         n == "run.xdmf" || (name.extension() == ".xdmf") ||
         n == "figures"; // plot_tank.py's, drawn from the run's results: stale beside a new run's
}

namespace {
// The error for a folder whose lock another run holds, naming that run (its pid, from the lock file).
[[noreturn]] void throw_locked(const fs::path& folder) {
  std::ifstream in(folder / kLock);
  std::string who;
  std::getline(in, who);
  throw InputError(
      fmt::format("output folder '{}' is being written by another run ({}); wait for it to end or "
                  "choose another folder with --output",
                  folder.string(), who.empty() ? "pid unknown" : who));
}

// Refuses a folder whose lock another process holds, without creating anything.
void refuse_if_locked(const fs::path& folder) {
  const auto file = folder / kLock;
  const int fd = ::open(file.c_str(), O_RDONLY);
  if (fd < 0)
    return;
  const bool held = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  if (!held)
    return;
  throw_locked(folder);
}
} // namespace

std::shared_ptr<OutputFolder::Lock> OutputFolder::lock(const fs::path& folder) {
  auto l = std::make_shared<Lock>();
  const auto file = folder / kLock;
  l->fd = ::open(file.c_str(), O_RDWR | O_CREAT, 0644);
  if (l->fd < 0)
    throw InputError(
        fmt::format("cannot write in output folder '{}': {}", folder.string(), std::strerror(errno)));
  if (::flock(l->fd, LOCK_EX | LOCK_NB) != 0)
    throw_locked(folder);
  const std::string who = fmt::format("pid {}", ::getpid());
  if (::ftruncate(l->fd, 0) == 0 && ::pwrite(l->fd, who.data(), who.size(), 0) < 0) {
    // the pid is only a hint for the message above
  }
  return l;
}

OutputFolder OutputFolder::create(const fs::path& path, bool overwrite) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (!fs::exists(status)) {
    fs::create_directories(path, ec);
    if (ec)
      throw InputError(fmt::format("cannot create output folder '{}': {}", path.string(), ec.message()));
    return OutputFolder(path, false, lock(path));
  }
  if (!fs::is_directory(status))
    throw InputError(fmt::format("output folder '{}' exists and is not a directory", path.string()));
  refuse_if_locked(path);
  std::size_t entries = 0;
  std::string first;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.path().filename() == kLock)
      continue;
    if (entries++ == 0)
      first = e.path().filename().string();
  }
  if (entries > 0 && !overwrite)
    throw InputError(
        fmt::format("output folder '{}' exists and is not empty ({} entr{}, e.g. '{}'); choose "
                    "another folder with --output, continue its run with --resume, or pass "
                    "--overwrite (the earlier results are kept in previous_run/ until the new run "
                    "completes)",
                    path.string(), entries, entries == 1 ? "y" : "ies", first));
  auto l = lock(path); // before anything moves: never touch a folder another run writes
  bool moved = false;
  if (entries > 0) {
    const fs::path prev = path / kPrevious;
    std::vector<fs::path> run_files;
    for (const auto& e : fs::directory_iterator(path))
      if (is_run_file(e.path()))
        run_files.push_back(e.path());
    if (!run_files.empty() && fs::is_directory(prev, ec)) {
      // previous_run/ is still there: the run that moved it aside did not complete (a completed
      // run removes it), so it holds the last complete results and the files beside it are that
      // unfinished run's, which this run replaces. Two failed --overwrite runs in a row kept only
      // the second's files (the first replaced by the second, the complete results by the first).
      for (const auto& f : run_files) {
        fs::remove_all(f, ec);
        if (ec)
          throw InputError(
              fmt::format("cannot remove '{}' (an unfinished run's): {}", f.string(), ec.message()));
      }
      moved = true;
    } else if (!run_files.empty()) {
      fs::create_directories(prev, ec);
      if (ec)
        throw InputError(fmt::format("cannot create '{}': {}", prev.string(), ec.message()));
      for (const auto& f : run_files) {
        fs::rename(f, prev / f.filename(), ec);
        if (ec)
          throw InputError(
              fmt::format("cannot move '{}' into '{}': {}", f.string(), prev.string(), ec.message()));
      }
      moved = true;
    }
  }
  return OutputFolder(path, moved, std::move(l));
}

OutputFolder OutputFolder::open_existing(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec))
    throw InputError(fmt::format("--resume: output folder '{}' does not exist", path.string()));
  return OutputFolder(path, false, lock(path));
}

void OutputFolder::discard_previous() const {
  std::error_code ec;
  fs::remove_all(path_ / kPrevious, ec);
}

} // namespace lbmix::coupling
