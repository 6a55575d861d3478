#include "coupling/io/checkpoint.hpp"

#include "coupling/errors.hpp"

#include <algorithm>
#include <bit>
#include <cstring>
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

namespace {
constexpr const char* kChecksum = "checksum64";
constexpr const char* kArrays = "checksummed_arrays";

// splitmix64's finaliser: a bijection that mixes every bit into every other.
std::uint64_t finalise(std::uint64_t h) {
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebull;
  h ^= h >> 31;
  return h;
}

std::uint64_t block_checksum(const unsigned char* p, std::size_t n) {
  constexpr std::uint64_t k = 0x9e3779b97f4a7c15ull; // odd: multiplying by it is a bijection
  std::uint64_t h[4] = {1, 2, 3, 4};
  auto step = [&](std::uint64_t& lane, std::uint64_t w) {
    lane = (lane ^ w) * k;
    lane ^= lane >> 29;
  };
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int l = 0; l < 4; ++l) {
      std::uint64_t w;
      std::memcpy(&w, p + i + 8 * std::size_t(l), 8);
      step(h[l], w);
    }
  for (int l = 0; i < n; i += 8, ++l) { // the tail: whole or partial words, zero-padded
    std::uint64_t w = 0;
    std::memcpy(&w, p + i, std::min<std::size_t>(8, n - i));
    step(h[l], w);
  }
  std::uint64_t r = finalise(n);
  for (const std::uint64_t lane : h)
    r = finalise(r ^ lane);
  return r;
}
} // namespace

std::uint64_t checkpoint_checksum(const void* data, std::size_t bytes) {
  constexpr std::size_t block = std::size_t(1) << 24;
  const auto* p = static_cast<const unsigned char*>(data);
  const std::size_t blocks = (bytes + block - 1) / block;
  std::vector<std::uint64_t> part(blocks);
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (std::size_t b = 0; b < blocks; ++b)
    part[b] = block_checksum(p + b * block, std::min(block, bytes - b * block));
  std::uint64_t r = finalise(bytes ^ 0x6c626d6978ull);
  for (const std::uint64_t v : part)
    r = finalise(r ^ v);
  return r;
}

void CheckpointWriter::add_checksum(std::string_view name, const void* data, std::size_t bytes) {
  // An int64 attribute holding the hash's bits.
  file_->set_attribute(dataset(name), kChecksum, std::bit_cast<long long>(checkpoint_checksum(data, bytes)));
  arrays_.append(name);
  arrays_.push_back('\n');
}

void CheckpointReader::verify() const {
  if (!file_.has_attribute("/", kArrays))
    return; // written before the checksums
  const std::string list = file_.read_string_attribute("/", kArrays);
  std::size_t pos = 0;
  while (pos < list.size()) {
    const std::size_t end = list.find('\n', pos);
    const std::string name = list.substr(pos, end - pos);
    pos = end == std::string::npos ? list.size() : end + 1;
    if (name.empty())
      continue;
    const std::string d = dataset(name);
    auto corrupt = [&](const std::string& why) {
      return InputError(fmt::format("checkpoint '{}' is corrupt: array '{}' {}; resume from another "
                                    "checkpoint (an earlier copy) or start the run afresh",
                                    file_.path().string(), name, why));
    };
    if (!file_.exists(d) || !file_.has_attribute(d, kChecksum))
      throw corrupt("is missing or has lost its checksum");
    const auto stored = std::bit_cast<std::uint64_t>(file_.read_int_attribute(d, kChecksum));
    const auto bytes = file_.read_raw(d);
    const std::uint64_t h = checkpoint_checksum(bytes.data(), bytes.size());
    if (h != stored)
      throw corrupt(fmt::format("does not match its checksum (written {:016x}, read {:016x})", stored, h));
  }
}

void CheckpointWriter::commit() {
  if (!file_)
    throw std::logic_error(fmt::format("checkpoint '{}' committed twice", path_.string()));
  file_->set_attribute("/", kArrays, arrays_);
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
