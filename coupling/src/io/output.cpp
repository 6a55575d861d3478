#include "coupling/io/output.hpp"

#include "coupling/version.hpp"

#include <fmt/format.h>
#include <stdexcept>

namespace lbmix::coupling {

RunOutput::RunOutput(OutputFolder folder, std::string_view config_toml)
    : folder_(std::move(folder)), h5_(H5File::create(folder_.file("run.h5"))), xdmf_("run.h5") {
  h5_.set_attribute("/", "config", config_toml);
  h5_.set_attribute("/", "code_version", version_string());
  h5_.set_attribute("/", "version", version());
}

void RunOutput::append_series(std::string_view name, std::span<const double> row, std::string_view columns) {
  h5_.append_row(fmt::format("/series/{}", name), row, columns);
}

void RunOutput::write_points(std::string_view name, long long step, double time, std::span<const double> x,
                             std::span<const double> y, std::span<const double> z,
                             const std::vector<PointColumns>& columns) {
  const std::size_t n = x.size();
  if (y.size() != n || z.size() != n)
    throw std::invalid_argument(fmt::format("write_points '{}': x, y, z differ in length", name));
  const std::string group = step_group(fmt::format("/{}", name), step);
  // XDMF wants XYZ geometry as one [n×3] array: interleave (n spheres, not n nodes: cheap).
  std::vector<double> buf(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    buf[3 * i] = x[i];
    buf[3 * i + 1] = y[i];
    buf[3 * i + 2] = z[i];
  }
  h5_.write<double>(group + "/position", buf, {n, 3});
  h5_.set_attribute(group, "time", time);
  XdmfPoints pts{n, group + "/position", 8, {}};
  for (const auto& c : columns) {
    const std::string path = group + "/" + c.name;
    if (c.components.size() == 1) {
      if (c.components[0].size() != n)
        throw std::invalid_argument(
            fmt::format("write_points '{}': column '{}' has the wrong length", name, c.name));
      h5_.write<double>(path, c.components[0], {n});
      pts.attributes.push_back({c.name, {path}, false, 8, false});
    } else if (c.components.size() == 3) {
      for (int k = 0; k < 3; ++k) {
        if (c.components[k].size() != n)
          throw std::invalid_argument(
              fmt::format("write_points '{}': column '{}' has the wrong length", name, c.name));
        for (std::size_t i = 0; i < n; ++i)
          buf[3 * i + k] = c.components[k][i];
      }
      h5_.write<double>(path, buf, {n, 3});
      pts.attributes.push_back({c.name, {path}, true, 8, false});
    } else
      throw std::invalid_argument(
          fmt::format("write_points '{}': column '{}' needs 1 or 3 components", name, c.name));
  }
  xdmf_.add(std::string(name), time, pts);
}

template <class T>
void RunOutput::write_field(std::string_view grid, long long step, double time, const XdmfBlock& layout,
                            const std::vector<FieldColumns<T>>& fields, Stored stored) {
  const std::size_t count = layout.dims[0] * layout.dims[1] * layout.dims[2];
  const std::vector<std::size_t> shape{layout.dims[2], layout.dims[1], layout.dims[0]};
  const std::string group = step_group(fmt::format("/fields/{}", grid), step);
  const int precision = stored == Stored::float32   ? 4
                        : stored == Stored::float64 ? 8
                                                    : static_cast<int>(sizeof(T));
  XdmfBlock block = layout;
  block.attributes.clear();
  for (const auto& f : fields) {
    if (f.components.size() != 1 && f.components.size() != 3)
      throw std::invalid_argument(
          fmt::format("write_field '{}': '{}' needs 1 or 3 components", grid, f.name));
    std::vector<std::string> paths;
    for (std::size_t k = 0; k < f.components.size(); ++k) {
      if (f.components[k].size() != count)
        throw std::invalid_argument(fmt::format("write_field '{}': '{}' has {} values, the block {}", grid,
                                                f.name, f.components[k].size(), count));
      paths.push_back(f.components.size() == 1 ? group + "/" + f.name
                                               : fmt::format("{}/{}_{}", group, f.name, "xyz"[k]));
      h5_.write<T>(paths.back(), f.components[k], shape, stored);
    }
    block.attributes.push_back({f.name, paths, paths.size() == 3, precision, false});
  }
  h5_.set_attribute(group, "time", time);
  xdmf_.add(std::string(grid), time, block);
}

template void RunOutput::write_field<float>(std::string_view, long long, double, const XdmfBlock&,
                                            const std::vector<FieldColumns<float>>&, Stored);
template void RunOutput::write_field<double>(std::string_view, long long, double, const XdmfBlock&,
                                             const std::vector<FieldColumns<double>>&, Stored);

void RunOutput::flush() {
  h5_.flush();
  xdmf_.write(folder_.file("run.xdmf"));
}

void RunOutput::write_summary(const FlatJson& json) const {
  json.write(folder_.file("summary.json"));
}

template <class T>
std::vector<T> extract_slice(std::span<const T> field, std::array<std::size_t, 3> n, int axis,
                             std::size_t index) {
  if (field.size() != n[0] * n[1] * n[2] || axis < 0 || axis > 2 ||
      index >= n[static_cast<std::size_t>(axis)])
    throw std::invalid_argument("extract_slice: field size, axis or index out of range");
  std::array<std::size_t, 3> lo{0, 0, 0}, hi = n;
  lo[static_cast<std::size_t>(axis)] = index;
  hi[static_cast<std::size_t>(axis)] = index + 1;
  std::vector<T> out;
  out.reserve((hi[0] - lo[0]) * (hi[1] - lo[1]) * (hi[2] - lo[2]));
  for (std::size_t z = lo[2]; z < hi[2]; ++z)
    for (std::size_t y = lo[1]; y < hi[1]; ++y)
      for (std::size_t x = lo[0]; x < hi[0]; ++x)
        out.push_back(field[x + n[0] * (y + n[1] * z)]);
  return out;
}

template std::vector<float> extract_slice<float>(std::span<const float>, std::array<std::size_t, 3>, int,
                                                 std::size_t);
template std::vector<double> extract_slice<double>(std::span<const double>, std::array<std::size_t, 3>, int,
                                                   std::size_t);

} // namespace lbmix::coupling
