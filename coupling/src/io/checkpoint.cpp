#include "coupling/io/checkpoint.hpp"

#include "coupling/errors.hpp"

#include <fmt/format.h>

namespace lbmix::coupling {

namespace {
std::filesystem::path temp_of(const std::filesystem::path& p) {
  auto t = p;
  t += ".tmp";
  return t;
}
std::string absolute_dataset(std::string_view name) {
  // Built with append rather than "/" + std::string (which trips GCC 12's -Wrestrict false positive).
  std::string out;
  if (name.empty() || name.front() != '/')
    out.push_back('/');
  out.append(name);
  return out;
}
} // namespace

CheckpointWriter::CheckpointWriter(std::filesystem::path path)
    : path_(std::move(path)), tmp_(temp_of(path_)), file_(H5File::create(tmp_)) {}

CheckpointWriter::~CheckpointWriter() {
  if (file_) {
    file_.reset();
    std::error_code ec;
    std::filesystem::remove(tmp_, ec); // best effort: a destructor must not throw
  }
}

std::string CheckpointWriter::dataset(std::string_view name) {
  return absolute_dataset(name);
}
std::string CheckpointReader::dataset(std::string_view name) {
  return absolute_dataset(name);
}

void CheckpointWriter::commit() {
  if (!file_)
    throw std::logic_error(fmt::format("checkpoint '{}' committed twice", path_.string()));
  file_->close(); // HDF5 writes its metadata here: a failure (disk full) throws, the old checkpoint stays
  file_.reset();
  std::filesystem::rename(tmp_, path_);
}

CheckpointReader::CheckpointReader(const std::filesystem::path& path) : file_(H5File::open_read(path)) {}

std::size_t CheckpointReader::size(std::string_view name) const {
  const auto d = dataset(name);
  if (!file_.exists(d))
    throw InputError(fmt::format("checkpoint '{}' has no array '{}'", file_.path().string(), name));
  std::size_t n = 1;
  for (auto k : file_.dims(d))
    n *= k;
  return n;
}

} // namespace lbmix::coupling
