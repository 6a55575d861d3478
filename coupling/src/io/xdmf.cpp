#include "coupling/io/xdmf.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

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

std::string data_item(const std::string& h5, const std::string& path, const std::string& dims, int precision,
                      bool integer, const char* indent) {
  return fmt::format(
      "{}<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"{}\" Format=\"HDF\">{}:{}</DataItem>\n",
      indent, dims, integer ? "Int" : "Float", precision, escape(h5), escape(path));
}

std::string attribute(const std::string& h5, const XdmfAttribute& a, const std::string& dims,
                      const char* center) {
  std::string out = fmt::format("        <Attribute Name=\"{}\" AttributeType=\"{}\" Center=\"{}\">\n",
                                escape(a.name), a.vector ? "Vector" : "Scalar", center);
  out += data_item(h5, a.h5_path, a.vector ? dims + " 3" : dims, a.precision, a.integer, "          ");
  return out + "        </Attribute>\n";
}

void write_all(int fd, const std::string& text, off_t offset, const std::filesystem::path& path) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::pwrite(fd, text.data() + done, text.size() - done, offset + off_t(done));
    if (w < 0) {
      if (errno == EINTR)
        continue;
      throw std::runtime_error(
          fmt::format("cannot write XDMF file '{}': {}", path.string(), std::strerror(errno)));
    }
    done += std::size_t(w);
  }
}

} // namespace

std::string xdmf_grid(const std::string& name, double time, const XdmfBlock& b, const std::string& h5) {
  const bool cell = b.center == Center::cell;
  // Mesh nodes: one per value (node data) or one more than values (cell data), z y x order.
  const std::array<std::size_t, 3> mesh{b.dims[0] + (cell ? 1 : 0), b.dims[1] + (cell ? 1 : 0),
                                        b.dims[2] + (cell ? 1 : 0)};
  std::array<double, 3> origin = b.origin;
  if (cell)
    for (int i = 0; i < 3; ++i)
      origin[i] -= 0.5 * b.spacing[i];
  const std::string data_dims = fmt::format("{} {} {}", b.dims[2], b.dims[1], b.dims[0]);
  std::string g = fmt::format("      <Grid Name=\"{}\" GridType=\"Uniform\">\n", escape(name));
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
    g += attribute(h5, a, data_dims, cell ? "Cell" : "Node");
  return g + "      </Grid>\n";
}

std::string xdmf_grid(const std::string& name, double time, const XdmfPoints& p, const std::string& h5) {
  std::string g = fmt::format("      <Grid Name=\"{}\" GridType=\"Uniform\">\n", escape(name));
  g += fmt::format("        <Time Value=\"{:.17g}\"/>\n", time);
  g += fmt::format(
      "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{}\" NodesPerElement=\"1\"/>\n",
      p.count);
  g += "        <Geometry GeometryType=\"XYZ\">\n";
  g += data_item(h5, p.positions, fmt::format("{} 3", p.count), p.precision, false, "          ");
  g += "        </Geometry>\n";
  for (const auto& a : p.attributes)
    g += attribute(h5, a, fmt::format("{}", p.count), "Node");
  return g + "      </Grid>\n";
}

XdmfSeriesFile::XdmfSeriesFile(std::filesystem::path path, std::string collection)
    : path_(std::move(path)), collection_(std::move(collection)) {}

std::string XdmfSeriesFile::header() const {
  return fmt::format(
      "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\">\n"
      "  <Domain>\n    <Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">\n",
      escape(collection_));
}

const std::string& XdmfSeriesFile::tail() {
  static const std::string t = "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return t;
}

void XdmfSeriesFile::append(const std::string& grid) {
  std::string text;
  if (levels_ == 0) {
    text = header();
    tail_offset_ = 0;
  }
  text += grid;
  const std::size_t new_tail = tail_offset_ + text.size();
  text += tail();
  const int fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | (levels_ == 0 ? O_TRUNC : 0), 0644);
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("cannot open XDMF file '{}': {}", path_.string(), std::strerror(errno)));
  try {
    write_all(fd, text, off_t(tail_offset_), path_);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  tail_offset_ = new_tail;
  ++levels_;
}

void XdmfSeriesFile::rewrite(const std::vector<std::string>& grids) {
  std::error_code ec;
  if (grids.empty()) {
    std::filesystem::remove(path_, ec); // an empty temporal collection is not valid for ParaView
    levels_ = 0;
    tail_offset_ = 0;
    return;
  }
  std::string text = header();
  for (const auto& g : grids)
    text += g;
  const std::size_t tail_at = text.size();
  text += tail();
  auto tmp = path_;
  tmp += ".tmp";
  {
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    os << text;
    if (!os)
      throw std::runtime_error(fmt::format("cannot write XDMF file '{}'", tmp.string()));
  }
  std::filesystem::rename(tmp, path_);
  tail_offset_ = tail_at;
  levels_ = grids.size();
}

} // namespace lbmix::coupling
