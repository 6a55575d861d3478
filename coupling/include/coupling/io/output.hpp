#pragma once
// The run output of design.md: one folder holding run.h5 (config and version as attributes, time
// series, per-sphere snapshots, field slices and 3-D fields), run.xdmf beside it for ParaView,
// and summary.json. `RunOutput` ties OutputFolder, H5File and XdmfIndex together so that the time
// step writes a snapshot with one call and the index stays in step with the data.
//
// run.h5 layout:
//   /                       attributes: config (resolved TOML), code_version, version
//   /series/<name>          [n_rows × k] time series appended per output step, attribute "columns"
//   /<points>/<step>/...    per-sphere state at output step <step> (zero-padded 6 digits):
//                           position [n×3], and each attribute [n] or [n×3]; group attribute "time"
//   /fields/<grid>/<step>/<name>   3-D block or slice [nz][ny][nx]; group attribute "time"
#include "coupling/io/flat_json.hpp"
#include "coupling/io/h5.hpp"
#include "coupling/io/output_folder.hpp"
#include "coupling/io/xdmf.hpp"

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace lbmix::coupling {

// A per-point quantity in structure-of-arrays form: one span (scalar, e.g. radius) or three
// (vector, e.g. u_x, u_y, u_z), each of the point count.
struct PointColumns {
  std::string name;
  std::vector<std::span<const double>> components;
};

// A field on a block of nodes: one span (scalar) or three (vector), each dims[0]*dims[1]*dims[2]
// values with idx = x + nx*(y + ny*z). T is float or double.
template <class T>
struct FieldColumns {
  std::string name;
  std::vector<std::span<const T>> components;
};

class RunOutput {
public:
  // Creates run.h5 in `folder` (replacing a previous one: the folder's creation already decided
  // whether that is allowed) and writes the attributes config = `config_toml`, code_version =
  // version_string() and version = version().
  RunOutput(OutputFolder folder, std::string_view config_toml);

  const OutputFolder& folder() const { return folder_; }
  H5File& h5() { return h5_; }
  XdmfIndex& xdmf() { return xdmf_; }

  // Appends one row to /series/<name> (columns named on first use, e.g. "t_s,gap_m,u_m_s").
  void append_series(std::string_view name, std::span<const double> row, std::string_view columns = "");

  // Writes the points (spheres) of output step `step` at `time` under /<name>/<step>/ and adds
  // them to run.xdmf as series `name`. x, y, z and every column have the same length n.
  void write_points(std::string_view name, long long step, double time, std::span<const double> x,
                    std::span<const double> y, std::span<const double> z,
                    const std::vector<PointColumns>& columns);

  // Writes a block (a 3-D field or a slice, see XdmfBlock for dims/origin/spacing/center) of
  // output step `step` under /fields/<grid>/<step>/ and adds it to run.xdmf as series `grid`.
  // Vectors are stored as <name>_x, <name>_y, <name>_z (no interleaving copy) and joined in XDMF.
  template <class T>
  void write_field(std::string_view grid, long long step, double time, const XdmfBlock& layout,
                   const std::vector<FieldColumns<T>>& fields, Stored stored = Stored::float32);

  // Rewrites run.xdmf and flushes run.h5 (call after each output step; both stay readable if the
  // run dies later).
  void flush();
  // Writes summary.json (atomically).
  void write_summary(const FlatJson& json) const;

private:
  OutputFolder folder_;
  H5File h5_;
  XdmfIndex xdmf_;
};

// Copies the plane `index` normal to `axis` (0 = x, 1 = y, 2 = z) out of a field of nx*ny*nz
// values (idx = x + nx*(y + ny*z)); the slice keeps the field's index order with that axis of
// length 1, so it is written with XdmfBlock::dims = {nx, 1, nz} etc.
template <class T>
std::vector<T> extract_slice(std::span<const T> field, std::array<std::size_t, 3> dims, int axis,
                             std::size_t index);

} // namespace lbmix::coupling
