#include "coupling/io/xdmf.hpp"

#include <fmt/format.h>
#include <fstream>
#include <stdexcept>

namespace lbmix::coupling {

namespace {

std::string escape(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
    case '&':
      out += "&amp;";
      break;
    case '<':
      out += "&lt;";
      break;
    case '>':
      out += "&gt;";
      break;
    case '"':
      out += "&quot;";
      break;
    default:
      out += c;
    }
  }
  return out;
}

// A HDF DataItem of shape `dims` (outermost first).
std::string data_item(const std::string& h5, const std::string& path, const std::string& dims, int precision,
                      bool integer, const char* indent) {
  return fmt::format(
      "{}<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:{}</DataItem>\n",
      indent, dims, integer ? "Int" : "Float", precision, escape(h5), escape(path));
}

std::string attribute(const std::string& h5, const XdmfAttribute& a, const std::string& dims,
                      const char* center) {
  const bool vector = a.vector || a.h5_paths.size() == 3;
  if (a.h5_paths.size() != 1 && a.h5_paths.size() != 3)
    throw std::invalid_argument(fmt::format("XDMF attribute '{}' needs 1 or 3 datasets", a.name));
  std::string out = fmt::format("        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n",
                                escape(a.name), vector ? "Vector" : "Scalar", center);
  if (a.h5_paths.size() == 1)
    out += data_item(h5, a.h5_paths[0], vector ? dims + " 3" : dims, a.precision, a.integer, "          ");
  else {
    out += fmt::format(
        "          <DataItem ItemType=\"Function\" Function=\"JOIN($0, $1, $2)\" Dimensions=\"{} 3\">\n",
        dims);
    for (const auto& p : a.h5_paths)
      out += data_item(h5, p, dims, a.precision, a.integer, "            ");
    out += "          </DataItem>\n";
  }
  return out + "        </Attribute>\n";
}

} // namespace

XdmfIndex::Series& XdmfIndex::series(const std::string& name) {
  for (auto& s : series_)
    if (s.name == name)
      return s;
  series_.push_back({name, {}});
  return series_.back();
}

void XdmfIndex::add(const std::string& name, double time, const XdmfBlock& b) {
  auto& s = series(name);
  const bool cell = b.center == Center::cell;
  // Mesh nodes: one per value (node data) or one more than values (cell data), z y x order.
  const std::array<std::size_t, 3> mesh{b.dims[0] + (cell ? 1 : 0), b.dims[1] + (cell ? 1 : 0),
                                        b.dims[2] + (cell ? 1 : 0)};
  std::array<double, 3> origin = b.origin;
  if (cell)
    for (int i = 0; i < 3; ++i)
      origin[i] -= 0.5 * b.spacing[i];
  const std::string data_dims = fmt::format("{} {} {}", b.dims[2], b.dims[1], b.dims[0]);
  std::string g =
      fmt::format("      <Grid Name=\"{}_{}\" GridType=\"Uniform\">\n", escape(name), s.grids.size());
  g += fmt::format("        <Time Value=\"{:.17g}\"/>\n", time);
  g += fmt::format("        <Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"{} {} {}\"/>\n", mesh[2],
                   mesh[1], mesh[0]);
  g += "        <Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n";
  g += fmt::format(
      "          <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{:.17g} "
      "{:.17g} {:.17g}</DataItem>\n",
      origin[2], origin[1], origin[0]);
  g += fmt::format(
      "          <DataItem Dimensions=\"3\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">{:.17g} "
      "{:.17g} {:.17g}</DataItem>\n",
      b.spacing[2], b.spacing[1], b.spacing[0]);
  g += "        </Geometry>\n";
  for (const auto& a : b.attributes)
    g += attribute(h5_name_, a, data_dims, cell ? "Cell" : "Node");
  s.grids.push_back(g + "      </Grid>\n");
}

void XdmfIndex::add(const std::string& name, double time, const XdmfPoints& p) {
  auto& s = series(name);
  if (p.count == 0)
    return;
  std::string g =
      fmt::format("      <Grid Name=\"{}_{}\" GridType=\"Uniform\">\n", escape(name), s.grids.size());
  g += fmt::format("        <Time Value=\"{:.17g}\"/>\n", time);
  g += fmt::format(
      "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n",
      p.count);
  g += "        <Geometry GeometryType=\"XYZ\">\n";
  g += data_item(h5_name_, p.positions, fmt::format("{} 3", p.count), p.precision, false, "          ");
  g += "        </Geometry>\n";
  for (const auto& a : p.attributes)
    g += attribute(h5_name_, a, fmt::format("{}", p.count), "Node");
  s.grids.push_back(g + "      </Grid>\n");
}

std::string XdmfIndex::text() const {
  std::string out =
      "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n";
  for (const auto& s : series_) {
    if (s.grids.empty())
      continue; // an empty temporal collection is not valid for ParaView's readers
    out += fmt::format("    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
                       escape(s.name));
    for (const auto& g : s.grids)
      out += g;
    out += "    </Grid>\n";
  }
  return out + "  </Domain>\n</Xdmf>\n";
}

void XdmfIndex::write(const std::filesystem::path& path) const {
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream os(tmp);
    if (!os)
      throw std::runtime_error(fmt::format("cannot write XDMF file '{}'", path.string()));
    os << text();
    if (!os)
      throw std::runtime_error(fmt::format("error while writing XDMF file '{}'", path.string()));
  }
  std::filesystem::rename(tmp, path);
}

} // namespace lbmix::coupling
