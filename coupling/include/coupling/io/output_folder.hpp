#pragma once
// The output folder contract (design.md "Interfaces the checks rely on"; issue 5): a run writes
// run.h5, run.xdmf, summary.json and checkpoints into one folder, and an existing output is never
// overwritten unless the user said so (--overwrite). Even then nothing is deleted: only the files
// the run writes are replaced, so a user's notes or plots in the folder survive.
#include <filesystem>
#include <string_view>
#include <utility>

namespace lbmix::coupling {

class OutputFolder {
public:
  // Creates `path` (and parents) if absent and returns it. If `path` exists and is not a
  // directory, or is a non-empty directory and `overwrite` is false, throws InputError naming the
  // folder and what it holds (exit 2) without touching anything. An empty existing directory is
  // accepted as is.
  static OutputFolder create(const std::filesystem::path& path, bool overwrite);

  const std::filesystem::path& path() const { return path_; }
  // `path()/name`.
  std::filesystem::path file(std::string_view name) const { return path_ / name; }
  // Whether create() found a non-empty folder and was allowed to overwrite in it.
  bool reused() const { return reused_; }

private:
  OutputFolder(std::filesystem::path p, bool reused) : path_(std::move(p)), reused_(reused) {}
  std::filesystem::path path_;
  bool reused_ = false;
};

} // namespace lbmix::coupling
