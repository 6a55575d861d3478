#include "coupling/io/h5.hpp"

#include "coupling/errors.hpp"

#include <fmt/format.h>
#include <numeric>
#include <stdexcept>

namespace lbmix::coupling {

namespace {

template <class T>
hid_t mem_type() {
  if constexpr (std::is_same_v<T, double>)
    return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, float>)
    return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return H5T_NATIVE_UINT64;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return H5T_NATIVE_UINT32;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return H5T_NATIVE_UINT8;
  else
    static_assert(sizeof(T) == 0, "unsupported HDF5 element type");
}

// HDF5 returns negative ids/status on failure; turn that into an exception naming the object.
hid_t check(hid_t id, std::string_view what, std::string_view object, const std::filesystem::path& file) {
  if (id < 0)
    throw std::runtime_error(fmt::format("HDF5: {} failed for '{}' in '{}'", what, object, file.string()));
  return id;
}

// File access without HDF5's file locks: the run's writer updates a shadow copy that readers do not
// open, and a reader that still holds an earlier run.h5 (now recycled as the shadow) must not make
// the writer fail (io/output.hpp). Readers of run.h5 then need no HDF5_USE_FILE_LOCKING either.
H5Id access_plist() {
  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5Pset_file_locking(fapl.get(), false, true);
  return fapl;
}

H5Id link_create_plist() {
  H5Id lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

hsize_t element_count(const std::vector<hsize_t>& d) {
  return std::accumulate(d.begin(), d.end(), hsize_t{1}, std::multiplies<>());
}

std::vector<hsize_t> dataset_dims(hid_t ds) {
  H5Id space(H5Dget_space(ds), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> d(static_cast<std::size_t>(std::max(rank, 0)));
  if (rank > 0)
    H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
  return d;
}

} // namespace

H5Id& H5Id::operator=(H5Id&& o) noexcept {
  if (this != &o) {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = H5I_INVALID_HID;
  }
  return *this;
}

void H5Id::reset() {
  if (id_ >= 0 && close_ != nullptr)
    close_(id_);
  id_ = H5I_INVALID_HID;
}

H5File H5File::create(const std::filesystem::path& path) {
  // Our own messages name the file and object; HDF5's automatic error-stack printing would only
  // repeat them on stderr.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  H5Id f(H5Fcreate(path.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access_plist().get()), H5Fclose);
  if (!f.valid())
    throw std::runtime_error(fmt::format("cannot create HDF5 file '{}'", path.string()));
  return H5File(std::move(f), path);
}

H5File H5File::open_read(const std::filesystem::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(fmt::format("HDF5 file '{}' does not exist", path.string()));
  H5Id f(H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, access_plist().get()), H5Fclose);
  if (!f.valid())
    throw InputError(fmt::format("'{}' is not a readable HDF5 file", path.string()));
  return H5File(std::move(f), path);
}

H5File H5File::open_rw(const std::filesystem::path& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  H5Id f(H5Fopen(path.string().c_str(), H5F_ACC_RDWR, access_plist().get()), H5Fclose);
  if (!f.valid())
    throw std::runtime_error(fmt::format("cannot open HDF5 file '{}' for writing", path.string()));
  return H5File(std::move(f), path);
}

bool H5File::has_attribute(std::string_view object, std::string_view name) const {
  const std::string o = object.empty() ? "/" : std::string(object), n(name);
  if (!exists(o))
    return false;
  return H5Aexists_by_name(file_.get(), o.c_str(), n.c_str(), H5P_DEFAULT) > 0;
}

namespace {
herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->emplace_back(name);
  return 0;
}
} // namespace

std::vector<std::string> H5File::children(std::string_view group) const {
  std::vector<std::string> out;
  const std::string g = group.empty() ? "/" : std::string(group);
  if (!exists(g))
    return out;
  H5Id obj(check(H5Gopen2(file_.get(), g.c_str(), H5P_DEFAULT), "open group", g, path_), H5Gclose);
  hsize_t idx = 0;
  check(H5Literate(obj.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &out), "list", g, path_);
  return out;
}

bool H5File::is_group(std::string_view object) const {
  const std::string o(object);
  if (!exists(o))
    return false;
  H5L_info_t li;
  if (H5Lget_info(file_.get(), o.c_str(), &li, H5P_DEFAULT) < 0 || li.type != H5L_TYPE_HARD)
    return false;
  H5O_info_t oi;
  if (H5Oget_info_by_name2(file_.get(), o.c_str(), &oi, H5O_INFO_BASIC, H5P_DEFAULT) < 0)
    return false;
  return oi.type == H5O_TYPE_GROUP;
}

void H5File::link_external(std::string_view path_sv, std::string_view file, std::string_view target) {
  const std::string p(path_sv), f(file), t(target.empty() ? "/" : std::string(target));
  const auto lcpl = link_create_plist();
  check(H5Lcreate_external(f.c_str(), t.c_str(), file_.get(), p.c_str(), lcpl.get(), H5P_DEFAULT),
        "create external link", p, path_);
}

void H5File::remove(std::string_view path_sv) {
  const std::string p(path_sv);
  if (exists(p))
    check(H5Ldelete(file_.get(), p.c_str(), H5P_DEFAULT), "delete", p, path_);
}

void H5File::truncate_rows(std::string_view path_sv, std::size_t rows) {
  const std::string p(path_sv);
  H5Id ds(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
  auto d = dataset_dims(ds.get());
  if (d.empty() || d[0] <= rows)
    return;
  d[0] = rows;
  check(H5Dset_extent(ds.get(), d.data()), "shrink", p, path_);
}

bool H5File::exists(std::string_view object) const {
  if (object == "/" || object.empty())
    return true;
  // H5Lexists fails (rather than returning false) when an intermediate group is missing, so walk.
  std::string prefix;
  std::size_t pos = object.front() == '/' ? 1 : 0;
  while (pos <= object.size()) {
    const auto slash = object.find('/', pos);
    prefix = std::string(object.substr(0, slash));
    if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0)
      return false;
    if (slash == std::string_view::npos)
      break;
    pos = slash + 1;
  }
  return true;
}

void H5File::flush() {
  if (file_.valid() && H5Fflush(file_.get(), H5F_SCOPE_GLOBAL) < 0)
    throw std::runtime_error(fmt::format("HDF5: flushing '{}' failed", path_.string()));
}

void H5File::close() {
  if (!file_.valid())
    return;
  const herr_t flushed = H5Fflush(file_.get(), H5F_SCOPE_GLOBAL);
  const herr_t closed = H5Fclose(file_.release());
  if (flushed < 0 || closed < 0)
    throw std::runtime_error(
        fmt::format("HDF5: closing '{}' failed (its last writes did not reach the disk)", path_.string()));
}

hid_t H5File::open_object(std::string_view object, H5Id& holder) const {
  const std::string o = object.empty() ? "/" : std::string(object);
  if (exists(o))
    holder = H5Id(check(H5Oopen(file_.get(), o.c_str(), H5P_DEFAULT), "open", o, path_), H5Oclose);
  else {
    const auto lcpl = link_create_plist();
    holder = H5Id(check(H5Gcreate2(file_.get(), o.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                        "create group", o, path_),
                  H5Gclose);
  }
  return holder.get();
}

namespace {
// Removes `name` from `obj` if present, so that set_attribute replaces.
void drop_attribute(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) > 0)
    H5Adelete(obj, name.c_str());
}
} // namespace

void H5File::set_attribute(std::string_view object, std::string_view name_sv, std::string_view text) {
  H5Id obj;
  open_object(object, obj);
  const std::string name(name_sv);
  drop_attribute(obj.get(), name);
  H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  H5Id attr(check(H5Acreate2(obj.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                  "create attribute", name, path_),
            H5Aclose);
  const std::string s(text);
  const char* p = s.c_str();
  check(H5Awrite(attr.get(), type.get(), &p), "write attribute", name, path_);
}

void H5File::write_numeric_attribute(std::string_view object, std::string_view name_sv, hid_t file_type,
                                     hid_t mem_type, const void* data, bool scalar, std::size_t count) {
  H5Id obj;
  open_object(object, obj);
  const std::string name(name_sv);
  drop_attribute(obj.get(), name);
  const hsize_t n = count;
  H5Id space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  H5Id attr(check(H5Acreate2(obj.get(), name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                  "create attribute", name, path_),
            H5Aclose);
  check(H5Awrite(attr.get(), mem_type, data), "write attribute", name, path_);
}

void H5File::set_attribute(std::string_view object, std::string_view name, double value) {
  write_numeric_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value, true);
}

void H5File::set_attribute(std::string_view object, std::string_view name, long long value) {
  write_numeric_attribute(object, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &value, true);
}

void H5File::set_attribute(std::string_view object, std::string_view name,
                           const std::vector<double>& values) {
  write_numeric_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), false,
                          values.size());
}

std::string H5File::read_string_attribute(std::string_view object, std::string_view name_sv) const {
  const std::string o = object.empty() ? "/" : std::string(object), name(name_sv);
  H5Id obj(check(H5Oopen(file_.get(), o.c_str(), H5P_DEFAULT), "open", o, path_), H5Oclose);
  H5Id attr(check(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), "open attribute", name, path_), H5Aclose);
  H5Id ftype(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING)
    throw InputError(fmt::format("attribute '{}' of '{}' in '{}' is not a string", name, o, path_.string()));
  H5Id mtype(H5Tcopy(H5T_C_S1), H5Tclose);
  if (H5Tis_variable_str(ftype.get()) > 0) {
    H5Tset_size(mtype.get(), H5T_VARIABLE);
    H5Tset_cset(mtype.get(), H5Tget_cset(ftype.get()));
    char* p = nullptr;
    check(H5Aread(attr.get(), mtype.get(), &p), "read attribute", name, path_);
    std::string out = p != nullptr ? std::string(p) : std::string();
    H5free_memory(p);
    return out;
  }
  const std::size_t n = H5Tget_size(ftype.get());
  H5Tset_size(mtype.get(), n);
  std::string out(n, '\0');
  check(H5Aread(attr.get(), mtype.get(), out.data()), "read attribute", name, path_);
  out.resize(out.find('\0') == std::string::npos ? n : out.find('\0'));
  return out;
}

double H5File::read_double_attribute(std::string_view object, std::string_view name_sv) const {
  const std::string o = object.empty() ? "/" : std::string(object), name(name_sv);
  H5Id obj(check(H5Oopen(file_.get(), o.c_str(), H5P_DEFAULT), "open", o, path_), H5Oclose);
  H5Id attr(check(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), "open attribute", name, path_), H5Aclose);
  double v = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v), "read attribute", name, path_);
  return v;
}

long long H5File::read_int_attribute(std::string_view object, std::string_view name_sv) const {
  const std::string o = object.empty() ? "/" : std::string(object), name(name_sv);
  H5Id obj(check(H5Oopen(file_.get(), o.c_str(), H5P_DEFAULT), "open", o, path_), H5Oclose);
  H5Id attr(check(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), "open attribute", name, path_), H5Aclose);
  long long v = 0;
  check(H5Aread(attr.get(), H5T_NATIVE_LLONG, &v), "read attribute", name, path_);
  return v;
}

template <class T>
void H5File::write(std::string_view path_sv, std::span<const T> data, const std::vector<std::size_t>& dims_in,
                   Stored stored) {
  const std::string p(path_sv);
  std::vector<hsize_t> dims(dims_in.begin(), dims_in.end());
  if (element_count(dims) != data.size())
    throw std::invalid_argument(fmt::format("HDF5 write '{}': {} values for shape of {} elements", p,
                                            data.size(), element_count(dims)));
  hid_t ftype = mem_type<T>();
  if constexpr (std::is_floating_point_v<T>) {
    if (stored == Stored::float32)
      ftype = H5T_IEEE_F32LE;
    else if (stored == Stored::float64)
      ftype = H5T_IEEE_F64LE;
  }
  H5Id space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  const auto lcpl = link_create_plist();
  H5Id ds(check(H5Dcreate2(file_.get(), p.c_str(), ftype, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
                "create dataset", p, path_),
          H5Dclose);
  if (!data.empty())
    check(H5Dwrite(ds.get(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write dataset", p,
          path_);
}

void H5File::append(std::string_view path_sv, double value) {
  const std::string p(path_sv);
  H5Id ds;
  if (!exists(p)) {
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = 1024;
    H5Id space(H5Screate_simple(1, &zero, &unlimited), H5Sclose);
    H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl.get(), 1, &chunk);
    const auto lcpl = link_create_plist();
    ds = H5Id(check(H5Dcreate2(file_.get(), p.c_str(), H5T_IEEE_F64LE, space.get(), lcpl.get(), dcpl.get(),
                               H5P_DEFAULT),
                    "create time series", p, path_),
              H5Dclose);
  } else
    ds = H5Id(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
  const auto d = dataset_dims(ds.get());
  if (d.size() != 1)
    throw std::invalid_argument(fmt::format("HDF5 append '{}': dataset is not 1-D", p));
  const hsize_t n = d[0] + 1, start = d[0], one = 1;
  check(H5Dset_extent(ds.get(), &n), "extend", p, path_);
  H5Id fspace(H5Dget_space(ds.get()), H5Sclose);
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, &start, nullptr, &one, nullptr);
  H5Id mspace(H5Screate_simple(1, &one, nullptr), H5Sclose);
  check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, &value), "append", p,
        path_);
}

void H5File::append_row(std::string_view path_sv, std::span<const double> row, std::string_view columns) {
  const std::string p(path_sv);
  if (row.empty())
    throw std::invalid_argument(fmt::format("HDF5 append_row '{}': empty row", p));
  const hsize_t k = row.size();
  H5Id ds;
  if (!exists(p)) {
    const hsize_t dims[2] = {0, k}, maxdims[2] = {H5S_UNLIMITED, k};
    const hsize_t chunk[2] = {std::max<hsize_t>(1, 4096 / k), k};
    H5Id space(H5Screate_simple(2, dims, maxdims), H5Sclose);
    H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_chunk(dcpl.get(), 2, chunk);
    const auto lcpl = link_create_plist();
    ds = H5Id(check(H5Dcreate2(file_.get(), p.c_str(), H5T_IEEE_F64LE, space.get(), lcpl.get(), dcpl.get(),
                               H5P_DEFAULT),
                    "create time series", p, path_),
              H5Dclose);
    if (!columns.empty()) {
      ds.reset();
      set_attribute(p, "columns", columns);
      ds = H5Id(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
    }
  } else
    ds = H5Id(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
  const auto d = dataset_dims(ds.get());
  if (d.size() != 2 || d[1] != k)
    throw std::invalid_argument(
        fmt::format("HDF5 append_row '{}': row of {} values does not match the dataset's columns", p, k));
  const hsize_t n[2] = {d[0] + 1, k}, start[2] = {d[0], 0}, count[2] = {1, k};
  check(H5Dset_extent(ds.get(), n), "extend", p, path_);
  H5Id fspace(H5Dget_space(ds.get()), H5Sclose);
  H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  H5Id mspace(H5Screate_simple(2, count, nullptr), H5Sclose);
  check(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, row.data()), "append",
        p, path_);
}

std::vector<std::size_t> H5File::dims(std::string_view path_sv) const {
  const std::string p(path_sv);
  H5Id ds(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
  const auto d = dataset_dims(ds.get());
  return {d.begin(), d.end()};
}

void H5File::check_stored_type(std::string_view p, hid_t ds, hid_t mtype) const {
  H5Id ftype(H5Dget_type(ds), H5Tclose);
  H5Id native(H5Tget_native_type(ftype.get(), H5T_DIR_ASCEND), H5Tclose);
  if (H5Tequal(native.get(), mtype) <= 0)
    throw InputError(
        fmt::format("dataset '{}' in '{}' is stored with a different element type ({} bytes, class {}) "
                    "than the one requested ({} bytes)",
                    p, path_.string(), H5Tget_size(ftype.get()), static_cast<int>(H5Tget_class(ftype.get())),
                    H5Tget_size(mtype)));
}

template <class T>
void H5File::read_into(std::string_view path_sv, std::span<T> out, bool exact_type) const {
  const std::string p(path_sv);
  if (!exists(p))
    throw InputError(fmt::format("'{}' has no dataset '{}'", path_.string(), p));
  H5Id ds(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
  const auto n = element_count(dataset_dims(ds.get()));
  if (n != out.size())
    throw InputError(
        fmt::format("dataset '{}' in '{}' has {} elements, expected {}", p, path_.string(), n, out.size()));
  if (exact_type)
    check_stored_type(p, ds.get(), mem_type<T>());
  if (n > 0)
    check(H5Dread(ds.get(), mem_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read", p, path_);
}

std::vector<unsigned char> H5File::read_raw(std::string_view path_sv) const {
  const std::string p(path_sv);
  if (!exists(p))
    throw InputError(fmt::format("'{}' has no dataset '{}'", path_.string(), p));
  H5Id ds(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
  H5Id type(check(H5Dget_type(ds.get()), "type of", p, path_), H5Tclose);
  const std::size_t n = element_count(dataset_dims(ds.get())), size = H5Tget_size(type.get());
  std::vector<unsigned char> out(n * size);
  if (n > 0)
    check(H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "read", p, path_);
  return out;
}

template <class T>
std::vector<T> H5File::read(std::string_view path_sv, bool exact_type) const {
  const std::string p(path_sv);
  if (!exists(p))
    throw InputError(fmt::format("'{}' has no dataset '{}'", path_.string(), p));
  std::vector<T> out(element_count([&] {
    H5Id ds(check(H5Dopen2(file_.get(), p.c_str(), H5P_DEFAULT), "open", p, path_), H5Dclose);
    return dataset_dims(ds.get());
  }()));
  read_into<T>(p, std::span<T>(out), exact_type);
  return out;
}

#define LBMIX_H5_INSTANTIATE(T)                                                                              \
  template void H5File::write<T>(std::string_view, std::span<const T>, const std::vector<std::size_t>&,      \
                                 Stored);                                                                    \
  template std::vector<T> H5File::read<T>(std::string_view, bool) const;                                     \
  template void H5File::read_into<T>(std::string_view, std::span<T>, bool) const;
LBMIX_H5_INSTANTIATE(double)
LBMIX_H5_INSTANTIATE(float)
LBMIX_H5_INSTANTIATE(std::int64_t)
LBMIX_H5_INSTANTIATE(std::int32_t)
LBMIX_H5_INSTANTIATE(std::uint64_t)
LBMIX_H5_INSTANTIATE(std::uint32_t)
LBMIX_H5_INSTANTIATE(std::uint8_t)
#undef LBMIX_H5_INSTANTIATE

void h5_no_cleanup_at_exit() {
  H5dont_atexit();
}

std::string step_group(std::string_view parent, long long index) {
  std::string p(parent);
  if (p.empty() || p.back() != '/')
    p += '/';
  return fmt::format("{}{:010d}", p, index);
}

} // namespace lbmix::coupling
