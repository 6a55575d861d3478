#pragma once
// The output folder contract (design.md "Interfaces the checks rely on"): a run writes run.h5, the
// XDMF files, fields/, summary.json, config.toml and checkpoint.h5 into one folder.
// - An existing non-empty folder is refused unless the user says --overwrite (InputError, exit 2,
//   nothing touched). With --overwrite the earlier run's files are not deleted or truncated: they
//   are moved into previous_run/ and removed only once the new run has completed
//   (discard_previous), so a new run that dies leaves the old results intact beside it. Where
//   previous_run/ is still there (the last run here was such a run), it is kept and the unfinished
//   run's files beside it are replaced: nothing complete is lost until a run completes. Files the
//   run does not write (a user's notes and plots; plot_tank.py's figures/ moves with the run's
//   results) stay where they are.
// - A folder is locked while a run writes it (an flock on .lbmix.lock, released by the kernel when
//   the process ends, even by SIGKILL): a second run into the same folder is refused with the pid
//   of the one writing it.
#include <filesystem>
#include <memory>
#include <string_view>
#include <utility>

namespace lbmix::coupling {

class OutputFolder {
public:
  // A folder for a new run (created with parents if absent). See above for existing folders.
  static OutputFolder create(const std::filesystem::path& path, bool overwrite);
  // The folder of an earlier run, to continue it (--resume): it must exist; it is locked.
  static OutputFolder open_existing(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  // `path()/name`.
  std::filesystem::path file(std::string_view name) const { return path_ / name; }
  // Whether create() moved an earlier run's files into previous_run/.
  bool reused() const { return reused_; }
  // Removes previous_run/ (call when the new run has completed).
  void discard_previous() const;

  // The files a run writes (moved aside by --overwrite).
  static bool is_run_file(const std::filesystem::path& name);

private:
  struct Lock;
  OutputFolder(std::filesystem::path p, bool reused, std::shared_ptr<Lock> lock)
      : path_(std::move(p)), reused_(reused), lock_(std::move(lock)) {}
  static std::shared_ptr<Lock> lock(const std::filesystem::path& folder);
  std::filesystem::path path_;
  bool reused_ = false;
  std::shared_ptr<Lock> lock_;
};

} // namespace lbmix::coupling
