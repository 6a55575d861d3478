#pragma once
// A thin RAII layer over the HDF5 C API (Debian's libhdf5 1.10) for run.h5 and checkpoints:
// attributes, fixed datasets written once (field snapshots, per-sphere state per output step)
// and extendible time series appended row by row. Datasets are addressed by absolute paths
// ("/series/spheres", "/fields/fluid/000012/ux"); groups on the way are created as needed.
// Array layout is C order: a 3-D field of nx*ny*nz nodes with idx = x + nx*(y + ny*z) (grid.txt)
// is the dataset [nz][ny][nx], so it is written straight from the solver's arrays.
// Not thread-safe (HDF5 1.10 serial): call from the serial part of the time step.
#include <cstdint>
#include <filesystem>
#include <hdf5.h>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

// Owns one hid_t and closes it with the matching H5?close.
class H5Id {
public:
  using Closer = herr_t (*)(hid_t);
  H5Id() = default;
  H5Id(hid_t id, Closer close) : id_(id), close_(close) {}
  H5Id(H5Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  H5Id& operator=(H5Id&& o) noexcept;
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  ~H5Id() { reset(); }
  void reset();
  hid_t get() const { return id_; }
  // Gives up ownership without closing (the caller closes).
  hid_t release() {
    const hid_t id = id_;
    id_ = H5I_INVALID_HID;
    return id;
  }
  bool valid() const { return id_ >= 0; }

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// How a floating-point array is stored in the file: as in memory, or converted (HDF5 converts
// during the write) to 32-bit or 64-bit floats. Single precision halves the size of field output.
enum class Stored { as_is, float32, float64 };

class H5File {
public:
  // Creates (truncating) `path`. Throws std::runtime_error naming the file on failure.
  static H5File create(const std::filesystem::path& path);
  // Opens an existing file read-only; throws InputError naming the file if it is missing or not
  // HDF5 (a checkpoint or result given by the user).
  static H5File open_read(const std::filesystem::path& path);
  // Opens an existing file for reading and writing; throws std::runtime_error naming the file.
  static H5File open_rw(const std::filesystem::path& path);

  hid_t id() const { return file_.get(); }
  const std::filesystem::path& path() const { return path_; }
  bool exists(std::string_view object) const;
  void flush();
  // Flushes and closes; throws std::runtime_error naming the file if either fails (a full disk
  // shows here: HDF5 writes its metadata at the flush). The destructor closes without checking.
  void close();

  // Attributes on `object` ("/" for the file, or a group or dataset, created as a group if absent).
  // Strings are variable-length UTF-8 (h5py reads them as str).
  void set_attribute(std::string_view object, std::string_view name, std::string_view text);
  void set_attribute(std::string_view object, std::string_view name, const char* text) {
    set_attribute(object, name, std::string_view(text));
  }
  void set_attribute(std::string_view object, std::string_view name, double value);
  void set_attribute(std::string_view object, std::string_view name, long long value);
  // A 1-D float64 array attribute (e.g. one factor per column).
  void set_attribute(std::string_view object, std::string_view name, const std::vector<double>& values);
  std::string read_string_attribute(std::string_view object, std::string_view name) const;
  double read_double_attribute(std::string_view object, std::string_view name) const;
  long long read_int_attribute(std::string_view object, std::string_view name) const;

  // Writes a new dataset of shape `dims` (product == data.size()) from `data`. T is one of
  // double, float, int64_t, int32_t, uint64_t, uint32_t, uint8_t. Throws if it exists.
  template <class T>
  void write(std::string_view path, std::span<const T> data, const std::vector<std::size_t>& dims,
             Stored stored = Stored::as_is);
  template <class T>
  void write(std::string_view path, const std::vector<T>& data, const std::vector<std::size_t>& dims,
             Stored stored = Stored::as_is) {
    write<T>(path, std::span<const T>(data), dims, stored);
  }

  // Extendible time series. append(): 1-D dataset [n] of doubles, one value per call.
  // append_row(): 2-D [n × k], one row of k values per call; k is fixed by the first call, and
  // `columns` (e.g. "t_s,gap_m,u_m_s") is stored as the attribute "columns" on that call.
  void append(std::string_view path, double value);
  void append_row(std::string_view path, std::span<const double> row, std::string_view columns = "");

  // Shape of a dataset.
  std::vector<std::size_t> dims(std::string_view path) const;
  bool has_attribute(std::string_view object, std::string_view name) const;
  // Names of the links in group `group` (datasets, groups, external links), in name order.
  std::vector<std::string> children(std::string_view group) const;
  bool is_group(std::string_view object) const;
  // An external link `path` -> object `target` ("/" for the root) of the file `file` (a path
  // relative to this file's folder, as HDF5 resolves it), so that h5py finds the object here.
  void link_external(std::string_view path, std::string_view file, std::string_view target);
  // Removes the link `path` (the object's space is not reclaimed). Nothing if absent.
  void remove(std::string_view path);
  // Shrinks the extendible dataset `path` to its first `rows` entries along its first axis.
  void truncate_rows(std::string_view path, std::size_t rows);
  // Reads a whole dataset converted to T. With `exact_type`, throws InputError unless the stored
  // type is exactly T (no conversion: checkpoints must round-trip bit for bit).
  template <class T>
  std::vector<T> read(std::string_view path, bool exact_type = false) const;
  // Reads into `out`, whose size must equal the dataset's element count (InputError otherwise).
  template <class T>
  void read_into(std::string_view path, std::span<T> out, bool exact_type = false) const;
  // The bytes of a whole dataset as stored (its own type, no conversion): for checksums.
  std::vector<unsigned char> read_raw(std::string_view path) const;

private:
  H5File(H5Id file, std::filesystem::path path) : file_(std::move(file)), path_(std::move(path)) {}
  hid_t open_object(std::string_view object, H5Id& holder) const;
  // Replaces attribute `name` of `object` by a scalar or by `count` values of `file_type` from `data`.
  void write_numeric_attribute(std::string_view object, std::string_view name, hid_t file_type,
                               hid_t mem_type, const void* data, bool scalar, std::size_t count = 1);
  void check_stored_type(std::string_view path, hid_t dataset, hid_t mem_type) const;
  H5Id file_;
  std::filesystem::path path_;
};

// Call first in a program: HDF5 then does not run its clean-up at exit. Every file is closed by its
// owner (RAII); a file whose write failed (disk full) cannot be closed cleanly, and HDF5's exit
// handler then crashes trying to flush it again (a segmentation fault after the error message).
void h5_no_cleanup_at_exit();

// "/parent/0000000042": the group of output step `index` under `parent`, zero-padded to ten
// digits so that h5ls and h5py list steps in order up to 10^10 steps.
std::string step_group(std::string_view parent, long long index);

} // namespace lbmix::coupling
