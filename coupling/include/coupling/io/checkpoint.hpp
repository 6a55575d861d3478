#pragma once
// Checkpoint primitives: named raw arrays and scalar attributes in an HDF5 file of their own,
// written atomically (to "<file>.tmp", then renamed over the file) so that a crash during a
// checkpoint never destroys the previous one. Arrays are stored in exactly their memory type and
// read back only into the same type, so a restart is bitwise (style.md item 9: restart
// equivalence). What goes in (populations, particle state, previous forces, impeller angle, step
// counter, RNG state) is the time step's business; this is only the container.
//
// Each array carries a 64-bit checksum of its bytes (attribute "checksum64"), and the file lists
// its arrays (attribute "checksummed_arrays"); CheckpointReader::verify() reads every listed array
// and refuses the file (InputError: corrupt) if one does not match. A change of one 8-byte word is
// always detected (every step of the hash is a bijection of its state), more by chance 1 - 2^-64:
// against bit flips and torn or overwritten blocks on the disk, not against anyone on purpose.
// A file written before the checksums has neither attribute and is read as before.
#include "coupling/io/h5.hpp"

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

class CheckpointWriter {
public:
  // Opens "<path>.tmp" for writing (truncating). Nothing at `path` changes until commit().
  explicit CheckpointWriter(std::filesystem::path path);
  CheckpointWriter(const CheckpointWriter&) = delete;
  CheckpointWriter& operator=(const CheckpointWriter&) = delete;
  // Without commit() (an exception on the way), the temporary file is removed.
  ~CheckpointWriter();

  // A 1-D array `name` (a plain name or a path like "particles/x"), stored as T.
  // T: double, float, int64_t, int32_t, uint64_t, uint32_t, uint8_t.
  template <class T>
  void write(std::string_view name, std::span<const T> data) {
    file_->write<T>(dataset(name), data, {data.size()});
    add_checksum(name, data.data(), data.size_bytes());
  }
  template <class T>
  void write(std::string_view name, const std::vector<T>& data) {
    write<T>(name, std::span<const T>(data));
  }
  void write_scalar(std::string_view name, double value) { file_->set_attribute("/", name, value); }
  void write_scalar(std::string_view name, long long value) { file_->set_attribute("/", name, value); }
  void write_scalar(std::string_view name, std::string_view text) { file_->set_attribute("/", name, text); }

  // Flushes, closes and renames the temporary file over `path`.
  void commit();

private:
  static std::string dataset(std::string_view name);
  void add_checksum(std::string_view name, const void* data, std::size_t bytes);
  std::filesystem::path path_, tmp_;
  std::optional<H5File> file_;
  std::string arrays_; // the names written, one per line
};

// The checksum of the checkpoints' arrays: 4 interleaved lanes over 8-byte words, in blocks of
// 16 MiB hashed in parallel and combined in order (the same value for any thread count).
std::uint64_t checkpoint_checksum(const void* data, std::size_t bytes);

class CheckpointReader {
public:
  // InputError naming the file if it is missing or not HDF5.
  explicit CheckpointReader(const std::filesystem::path& path);

  bool contains(std::string_view name) const { return file_.exists(dataset(name)); }
  // Element count of array `name`; InputError if absent.
  std::size_t size(std::string_view name) const;
  // Reads array `name` into `out`. InputError unless it exists, has out.size() elements and is
  // stored as exactly T.
  template <class T>
  void read(std::string_view name, std::span<T> out) const {
    file_.read_into<T>(dataset(name), out, true);
  }
  template <class T>
  std::vector<T> read(std::string_view name) const {
    return file_.read<T>(dataset(name), true);
  }
  double scalar_double(std::string_view name) const { return file_.read_double_attribute("/", name); }
  long long scalar_int(std::string_view name) const { return file_.read_int_attribute("/", name); }
  std::string scalar_string(std::string_view name) const { return file_.read_string_attribute("/", name); }
  // Reads every array the file lists and compares its checksum; InputError naming the file and
  // the first array that does not match (or is missing). Nothing for a file without checksums.
  void verify() const;

private:
  static std::string dataset(std::string_view name);
  H5File file_;
};

} // namespace lbmix::coupling
