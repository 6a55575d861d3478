#pragma once
// The output of a run (design.md "Interfaces the checks rely on"): one folder holding run.h5
// (config and version as attributes, time series, snapshots of the spheres and other point sets,
// field slices; 3-D fields in files of their own under fields/, linked into run.h5), one XDMF file
// per collection for ParaView, and summary.json.
//
// run.h5 layout (every dataset of a physical quantity has a `units` attribute naming its lattice
// unit, e.g. "lattice: dx/dt", and, where the run has [units], `si_units` and `to_si`, the factor
// that converts the stored lattice value to SI):
//   /                          attributes: config (resolved TOML), code_version, version, ...
//   /series/<name>             [rows x k] time series, one row per output step; attributes
//                              `columns` and `units` (comma-separated, one per column; a `t_s`
//                              column is already SI seconds: "SI: s"), with [units] also
//                              `si_units` (comma-separated) and `to_si` (one factor per column);
//                              the first column is always `step`
//   /<points>/<step>/...       a point set (spheres, impeller markers) at output step <step>:
//                              position [n x 3] and per point [n] or [n x 3]; group attributes step
//                              and, with [units], time_s
//   /fields/<grid>/<step>/...  a slice [nz][ny][nx] (scalars) or [nz][ny][nx][3] (vectors); each
//                              field dataset has `array_order`, `first_node_xyz` (the position of
//                              element [0][0][0]) and `spacing_xyz` (the file: `array_order`)
//   /fields/<grid>/<step>      3-D fields: an external link to fields/<grid>_<step>.h5 (h5py follows
//                              it; ParaView reads that file directly through <grid>.xdmf)
// Step groups are zero-padded to ten digits, so that they sort by step.
//
// Crash safety. The writer never opens run.h5 itself. Every output step's writes are queued and
// commit() applies them to a hidden shadow copy (.run.h5.shadow, kept one output behind), closes
// it and renames it over run.h5; the old run.h5 becomes the new shadow. A rename is atomic, so a
// process killed at any moment (SIGKILL included) leaves run.h5 as it was after the last or the
// one before the last commit: a complete, readable file with every row up to then; a failed write
// (disk full) leaves it untouched. The shadow is removed when the writer goes (a run's end). Readers can open
// run.h5 at any time and need nothing special (no HDF5_USE_FILE_LOCKING: the writer holds no lock on it). The
// XDMF files are appended after run.h5 is renamed, so they never point at data run.h5 does not hold yet.
#include "coupling/io/flat_json.hpp"
#include "coupling/io/h5.hpp"
#include "coupling/io/output_folder.hpp"
#include "coupling/io/units.hpp"
#include "coupling/io/xdmf.hpp"

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

// Per-point data: one value per point (components = 1) or three, interleaved x y z per point.
struct PointColumn {
  std::string name;
  std::vector<double> values;
  int components = 1;
  Quantity quantity = Quantity::dimensionless;
  bool integer = false; // stored as 64-bit integers (ids, type and motion codes)
  std::string codes;    // meaning of integer codes, written as the attribute `codes`
};

// A field on a block of nodes: one span (scalar) or three (the x, y, z components), each
// dims[0]*dims[1]*dims[2] values with idx = x + nx*(y + ny*z). T is float or double.
template <class T>
struct FieldColumn {
  std::string name;
  std::vector<std::span<const T>> components;
  Quantity quantity = Quantity::dimensionless;
};

class RunOutput {
public:
  // A new run's output in `folder`: run.h5 with `attributes` on its root (config, versions, ...).
  static std::unique_ptr<RunOutput>
  create(const OutputFolder& folder, std::optional<Units> units,
         const std::vector<std::pair<std::string, std::string>>& attributes);
  // Carries on the output of the run in `folder` after its checkpoint at `step`: removes what was
  // written after that step (series rows, snapshots, field files, XDMF time levels), safely
  // (the trimmed file replaces run.h5 by a rename), and rebuilds the shadow.
  static std::unique_ptr<RunOutput> resume(const OutputFolder& folder, std::optional<Units> units,
                                           long long step);

  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;
  ~RunOutput();

  const OutputFolder& folder() const { return folder_; }
  const std::optional<Units>& units() const { return units_; }

  // Queued until commit():
  // One row of /series/<name>; `columns` "step,t_s,..." (the first must be step) and one quantity
  // per column (the dataset's `units` attribute) are stored with the first row.
  void append_series(std::string_view name, std::vector<double> row, std::string_view columns,
                     const std::vector<Quantity>& quantities);
  // The point set `collection` at output step `step`: positions [n x 3] interleaved, columns.
  void write_points(std::string_view collection, long long step, std::vector<double> positions,
                    std::vector<PointColumn> columns);
  // A block (slice or 3-D field, XdmfBlock's dims/origin/spacing/center) of output step `step`.
  // With own_file the data goes to fields/<collection>_<step>.h5 at once (written to a temporary
  // and renamed), linked from run.h5 at the commit. Stored as float32 (`stored`).
  template <class T>
  void write_field(std::string_view collection, long long step, const XdmfBlock& layout,
                   const std::vector<FieldColumn<T>>& fields, bool own_file, Stored stored = Stored::float32);
  // A dataset that is replaced whole at each commit (running averages, profiles), with units.
  void replace_dataset(std::string_view path, std::vector<double> data, std::vector<std::size_t> dims,
                       Quantity quantity, std::string_view description = "");
  void set_attribute(std::string_view object, std::string_view name, std::string text);
  void set_attribute(std::string_view object, std::string_view name, double value);

  // Applies the queued writes: run.h5 replaced atomically, then the XDMF files appended. On a
  // failed write (disk full, ...) throws OutputError naming the file; run.h5 keeps every earlier
  // row and the run can be resumed from its last checkpoint.
  void commit();
  // Writes summary.json (atomically).
  void write_summary(const FlatJson& json) const;
  // Seconds spent in commit() so far (the cost of output).
  double commit_seconds() const { return commit_s_; }

private:
  using Op = std::function<void(H5File&)>;
  RunOutput(OutputFolder folder, std::optional<Units> units);
  void queue(Op op) { ops_.push_back(std::move(op)); }
  void units_attributes(const std::string& path, Quantity q);
  void register_collection(const std::string& collection, const std::string& parent);
  void xdmf_append(const std::string& collection, const std::string& group, const std::string& grid);
  void rebuild_xdmf(const H5File& f);

  OutputFolder folder_;
  std::optional<Units> units_;
  std::filesystem::path visible_, shadow_, previous_;
  std::vector<Op> ops_, last_ops_;
  std::map<std::string, std::string> collections_; // collection -> parent group
  std::map<std::string, std::unique_ptr<XdmfSeriesFile>> xdmf_;
  std::vector<std::pair<std::string, std::string>> pending_xdmf_; // collection, grid
  std::vector<std::string> series_seen_;
  double commit_s_ = 0;
};

// Copies the plane `index` normal to `axis` (0 = x, 1 = y, 2 = z) out of a field of nx*ny*nz
// values (idx = x + nx*(y + ny*z)); the slice keeps the field's index order with that axis of
// length 1, so it is written with XdmfBlock::dims = {nx, 1, nz} etc.
template <class T>
std::vector<T> extract_slice(std::span<const T> field, std::array<std::size_t, 3> dims, int axis,
                             std::size_t index);

} // namespace lbmix::coupling
