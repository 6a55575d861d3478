#pragma once
// run.xdmf: the light-weight XML index that lets ParaView (and VisIt) open the heavy data in
// run.h5. Each named series (e.g. "fluid", "slice_y", "spheres") is a temporal collection of
// grids; each grid points into run.h5 by dataset path, so the XML stays small and is rewritten
// whole (atomically) after each output step: a crashed run still leaves a valid index.
// Written to the XDMF 3 model (xdmf.org "XDMF Model and Format"): 3-D fields on a 3DCoRectMesh
// with ORIGIN_DXDYDZ geometry (values in z, y, x order), spheres as a Polyvertex point set.
#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace lbmix::coupling {

// Where data values sit: on the mesh nodes, or in the cells between them.
enum class Center { node, cell };

// One attribute of a grid: a scalar (one dataset) or a vector (one dataset with a trailing
// dimension of 3, or three scalar datasets joined by XDMF's JOIN function, which is how the
// solver's SoA velocity ux, uy, uz is written without a copy).
struct XdmfAttribute {
  std::string name;
  std::vector<std::string> h5_paths; // 1 path: scalar, or vector if `vector`; 3 paths: vector
  bool vector = false;               // with one path: the dataset is [..., 3]
  int precision = 8;                 // bytes per value as stored: 4 or 8
  bool integer = false;              // stored as integers (NumberType="Int")
};

// A 3-D block of values on a uniform grid. `dims` = (nx, ny, nz) values, the h5 dataset being
// [nz][ny][nx] (C order, x fastest). `origin` is the position of the first value and `spacing`
// the distance between values. With Center::cell each value is drawn as a cell around its
// position (the mesh then has dims+1 nodes starting at origin − spacing/2), which is how the LB
// nodes (cells of width Δ centred on integer positions, grid.txt) look right in ParaView.
// A slice is a block with one of dims equal to 1.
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

class XdmfIndex {
public:
  // `h5_name` is the HDF5 file name as written into the XML, relative to the .xdmf file.
  explicit XdmfIndex(std::string h5_name = "run.h5") : h5_name_(std::move(h5_name)) {}

  // Adds a time level of series `series`. A points grid with count == 0 is skipped: ParaView
  // rejects empty point sets. Series appear in the order first added.
  void add(const std::string& series, double time, const XdmfBlock& block);
  void add(const std::string& series, double time, const XdmfPoints& points);

  std::string text() const;
  // Writes text() to a temporary file beside `path` and renames it over `path`.
  void write(const std::filesystem::path& path) const;

private:
  struct Series {
    std::string name;
    std::vector<std::string> grids; // XML of each time level
  };
  Series& series(const std::string& name);
  std::string h5_name_;
  std::vector<Series> series_;
};

} // namespace lbmix::coupling
