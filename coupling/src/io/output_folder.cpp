#include "coupling/io/output_folder.hpp"

#include "coupling/errors.hpp"

#include <fmt/format.h>

namespace lbmix::coupling {

OutputFolder OutputFolder::create(const std::filesystem::path& path, bool overwrite) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (fs::exists(status)) {
    if (!fs::is_directory(status))
      throw InputError(fmt::format("output folder '{}' exists and is not a directory", path.string()));
    std::size_t entries = 0;
    std::string first;
    for (const auto& e : fs::directory_iterator(path)) {
      if (entries++ == 0)
        first = e.path().filename().string();
    }
    if (entries > 0 && !overwrite)
      throw InputError(
          fmt::format("output folder '{}' exists and is not empty ({} entr{}, e.g. '{}'); choose "
                      "another folder with --output or pass --overwrite to replace the run's files",
                      path.string(), entries, entries == 1 ? "y" : "ies", first));
    return OutputFolder(path, entries > 0);
  }
  fs::create_directories(path, ec);
  if (ec)
    throw InputError(fmt::format("cannot create output folder '{}': {}", path.string(), ec.message()));
  return OutputFolder(path, false);
}

} // namespace lbmix::coupling
