#pragma once
// XDMF index files: the light-weight XML that lets ParaView (and VisIt) open the heavy data in
// HDF5 files. Each collection of a run (the spheres, each slice, the 3-D fields, the impeller
// markers) has a file of its own, `<collection>.xdmf`, holding one temporal collection whose
// grids point into the HDF5 data by dataset path; each is opened on its own with File > Open
// and the default reader (ParaView 5.11: "Xdmf3 Reader S"), with its own times.
// Written to the XDMF 3 model (xdmf.org "XDMF Model and Format"): fields on a 3DCoRectMesh with
// ORIGIN_DXDYDZ geometry (values in z, y, x order), points as a Polyvertex set; every vector is
// ONE dataset with a trailing dimension of 3 (ParaView's readers skip XDMF "Function" items such
// as JOIN($0,$1,$2), so separate components would not load as a vector).
//
// XdmfSeriesFile appends a time level at a constant cost whatever the length of the run: the
// closing tags are overwritten in place by the new grid followed by the closing tags, in one
// write of a few kilobytes.
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace lbmix::coupling {

// Where data values sit: on the mesh nodes, or in the cells between them.
enum class Center { node, cell };

// One attribute of a grid: a scalar or a vector ([..., 3]) dataset of `file` (the grid's file if
// empty) at HDF5 path `h5_path`.
struct XdmfAttribute {
  std::string name;
  std::string h5_path;
  bool vector = false;  // the dataset has a trailing dimension of 3
  int precision = 8;    // bytes per value as stored: 4 or 8
  bool integer = false; // stored as integers (NumberType="Int")
};

// A 3-D block of values on a uniform grid. `dims` = (nx, ny, nz) values, the h5 dataset being
// [nz][ny][nx] (C order, x fastest; [nz][ny][nx][3] for vectors). `origin` is the position of the
// first value and `spacing` the distance between values. With Center::cell each value is drawn as
// a cell around its position (the mesh then has dims+1 nodes starting at origin - spacing/2),
// which is how the LB nodes (cells of width dx centred on integer positions) look right in
// ParaView. A slice is a block with one of dims equal to 1.
struct XdmfBlock {
  std::array<std::size_t, 3> dims{};
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> spacing{1, 1, 1};
  Center center = Center::cell;
  std::vector<XdmfAttribute> attributes;
};

// n points at `positions` (an h5 dataset [n][3]) with per-point attributes of length n or [n][3].
struct XdmfPoints {
  std::size_t count = 0;
  std::string positions;
  int precision = 8;
  std::vector<XdmfAttribute> attributes;
};

// The <Grid> element of one time level. `h5_file` is the HDF5 file's name relative to the .xdmf
// file; `time` the XDMF time value.
std::string xdmf_grid(const std::string& name, double time, const XdmfBlock& block,
                      const std::string& h5_file);
std::string xdmf_grid(const std::string& name, double time, const XdmfPoints& points,
                      const std::string& h5_file);

class XdmfSeriesFile {
public:
  // The file `path` (created at the first append) for the temporal collection `collection`.
  XdmfSeriesFile(std::filesystem::path path, std::string collection);
  // Appends one time level (a <Grid> from xdmf_grid). Throws std::runtime_error naming the file.
  void append(const std::string& grid);
  // Replaces the whole file by these time levels, atomically (write to a temporary, rename);
  // used when a resumed run drops the levels written after its checkpoint.
  void rewrite(const std::vector<std::string>& grids);
  const std::filesystem::path& path() const { return path_; }
  std::size_t levels() const { return levels_; }

private:
  std::string header() const;
  static const std::string& tail();
  std::filesystem::path path_;
  std::string collection_;
  std::size_t tail_offset_ = 0; // where the closing tags start
  std::size_t levels_ = 0;
};

} // namespace lbmix::coupling
