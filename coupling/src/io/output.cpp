#include "coupling/io/output.hpp"

#include "coupling/errors.hpp"
#include "coupling/version.hpp"

#include <algorithm>
#include <chrono>
#include <fmt/format.h>
#include <stdexcept>

namespace lbmix::coupling {

namespace {

namespace fs = std::filesystem;

constexpr const char* kVisible = "run.h5";
constexpr const char* kShadow = ".run.h5.shadow";
constexpr const char* kPrevious = ".run.h5.previous";
constexpr const char* kFieldOrderScalar = "[z][y][x] (C order, x fastest)";
constexpr const char* kFieldOrderVector = "[z][y][x][3] (C order, x fastest; the last index is the x, y, z "
                                          "component)";

std::vector<std::string> split_columns(std::string_view columns) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (pos <= columns.size()) {
    auto end = columns.find(',', pos);
    if (end == std::string_view::npos)
      end = columns.size();
    out.emplace_back(columns.substr(pos, end - pos));
    pos = end + 1;
  }
  return out;
}

// A series column already in SI seconds ("t_s": the time with [units]) rather than lattice units.
bool si_seconds_column(const std::string& name) {
  return name == "t_s";
}

// The per-column `units` (lattice), `si_units` and `to_si` of a series.
struct SeriesUnits {
  std::string lattice, si;
  std::vector<double> to_si;
};

SeriesUnits series_units(std::string_view columns, const std::vector<Quantity>& q,
                         const std::optional<Units>& units) {
  const auto names = split_columns(columns);
  SeriesUnits out;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const bool seconds = i < names.size() && si_seconds_column(names[i]);
    if (i) {
      out.lattice += ',';
      out.si += ',';
    }
    out.lattice += seconds ? "SI: s" : std::string(lattice_unit(q[i]));
    out.si += seconds ? "s" : q[i] == Quantity::dimensionless ? "1" : std::string(si_unit(q[i]));
    out.to_si.push_back(seconds || !units ? 1.0 : units->scale(q[i]));
  }
  return out;
}

// Splits "a=b,c=d" into pairs.
std::vector<std::pair<std::string, std::string>> parse_pairs(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    auto end = text.find(',', pos);
    if (end == std::string::npos)
      end = text.size();
    const std::string item = text.substr(pos, end - pos);
    const auto eq = item.find('=');
    if (eq != std::string::npos)
      out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    pos = end + 1;
  }
  return out;
}

bool all_digits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string field_file(const std::string& collection, long long step) {
  return fmt::format("fields/{}_{:010d}.h5", collection, step);
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

} // namespace

RunOutput::RunOutput(OutputFolder folder, std::optional<Units> units)
    : folder_(std::move(folder)), units_(std::move(units)), visible_(folder_.file(kVisible)),
      shadow_(folder_.file(kShadow)), previous_(folder_.file(kPrevious)) {}

// The shadow is needed only while the run writes (it is rebuilt from run.h5 by create and resume):
// a run that ends, or fails, leaves run.h5 alone instead of a second copy of it beside (a process
// killed outright leaves it, and the next resume replaces it).
RunOutput::~RunOutput() {
  remove_quietly(shadow_);
  remove_quietly(previous_);
}

std::unique_ptr<RunOutput>
RunOutput::create(const OutputFolder& folder, std::optional<Units> units,
                  const std::vector<std::pair<std::string, std::string>>& attributes) {
  std::unique_ptr<RunOutput> out(new RunOutput(folder, std::move(units)));
  remove_quietly(out->shadow_);
  remove_quietly(out->previous_);
  try {
    {
      auto tmp = out->visible_;
      tmp += ".tmp";
      auto f = H5File::create(tmp);
      f.set_attribute("/", "code_version", version_string());
      f.set_attribute("/", "version", version());
      f.set_attribute("/", "layout", "lbmix run.h5 v2: see the README's output section");
      f.set_attribute("/", "time_unit", "steps (dt); time_s with [units]");
      f.set_attribute("/", "array_order",
                      "fields [z][y][x] (scalars) and [z][y][x][3] (vectors), C order, x fastest, element "
                      "[k][j][i] at first_node_xyz + (i, j, k) spacing_xyz; points [n][3] as x, y, z");
      for (const auto& [k, v] : attributes)
        f.set_attribute("/", k, v);
      f.close();
      fs::rename(tmp, out->visible_);
    }
    fs::copy_file(out->visible_, out->shadow_, fs::copy_options::overwrite_existing);
  } catch (const std::exception& e) {
    throw OutputError(
        fmt::format("cannot create the run output in '{}': {}", folder.path().string(), e.what()));
  }
  return out;
}

std::unique_ptr<RunOutput> RunOutput::resume(const OutputFolder& folder, std::optional<Units> units,
                                             long long step) {
  std::unique_ptr<RunOutput> out(new RunOutput(folder, std::move(units)));
  if (!fs::exists(out->visible_))
    throw InputError(fmt::format("'{}' has no run.h5 to continue", folder.path().string()));
  remove_quietly(out->shadow_);
  remove_quietly(out->previous_);
  std::vector<std::string> dropped_files;
  auto tmp = out->visible_;
  tmp += ".tmp";
  try {
    fs::copy_file(out->visible_, tmp, fs::copy_options::overwrite_existing);
    {
      auto f = H5File::open_rw(tmp);
      if (f.has_attribute("/", "xdmf_collections"))
        for (const auto& [c, parent] : parse_pairs(f.read_string_attribute("/", "xdmf_collections")))
          out->collections_[c] = parent;
      // Series rows after the checkpoint (the first column is the step; rows are in step order).
      for (const auto& name : f.children("/series")) {
        const std::string p = "/series/" + name;
        const auto d = f.dims(p);
        if (d.size() != 2 || d[0] == 0)
          continue;
        const auto v = f.read<double>(p);
        std::size_t keep = 0;
        while (keep < d[0] && v[keep * d[1]] <= double(step))
          ++keep;
        f.truncate_rows(p, keep);
        out->series_seen_.push_back(name);
      }
      // Snapshot groups after the checkpoint.
      for (const auto& [c, parent] : out->collections_)
        for (const auto& child : f.children(parent))
          if (all_digits(child) && std::stoll(child) > step) {
            f.remove(parent + "/" + child);
            dropped_files.push_back(field_file(c, std::stoll(child)));
          }
      f.close();
    }
    fs::rename(tmp, out->visible_);
    for (const auto& df : dropped_files)
      remove_quietly(folder.file(df));
    fs::copy_file(out->visible_, out->shadow_, fs::copy_options::overwrite_existing);
    const auto f = H5File::open_read(out->visible_);
    out->rebuild_xdmf(f);
  } catch (const InputError&) {
    remove_quietly(tmp);
    throw;
  } catch (const std::exception& e) {
    remove_quietly(tmp);
    throw OutputError(
        fmt::format("cannot continue the output in '{}': {}", folder.path().string(), e.what()));
  }
  return out;
}

void RunOutput::rebuild_xdmf(const H5File& f) {
  for (const auto& [c, parent] : collections_) {
    std::vector<std::string> grids;
    for (const auto& child : f.children(parent)) {
      const std::string g = parent + "/" + child;
      if (all_digits(child) && f.has_attribute(g, "xdmf_grid"))
        grids.push_back(f.read_string_attribute(g, "xdmf_grid"));
    }
    auto& file = xdmf_[c];
    file = std::make_unique<XdmfSeriesFile>(folder_.file(c + ".xdmf"), c);
    file->rewrite(grids);
  }
}

void RunOutput::units_attributes(const std::string& path, Quantity q) {
  const std::string lu(lattice_unit(q));
  std::optional<std::pair<std::string, double>> si;
  if (units_ && q != Quantity::dimensionless)
    si = std::make_pair(std::string(si_unit(q)), units_->scale(q));
  queue([path, lu, si](H5File& f) {
    f.set_attribute(path, "units", lu);
    if (si) {
      f.set_attribute(path, "si_units", si->first);
      f.set_attribute(path, "to_si", si->second);
    }
  });
}

void RunOutput::register_collection(const std::string& collection, const std::string& parent) {
  if (collections_.count(collection))
    return;
  collections_[collection] = parent;
  std::string text;
  for (const auto& [c, p] : collections_)
    text += (text.empty() ? "" : ",") + c + "=" + p;
  queue([text](H5File& f) { f.set_attribute("/", "xdmf_collections", text); });
}

void RunOutput::xdmf_append(const std::string& collection, const std::string& group,
                            const std::string& grid) {
  queue([group, grid, collection](H5File& f) {
    f.set_attribute(group, "xdmf_collection", collection);
    f.set_attribute(group, "xdmf_grid", grid);
  });
  pending_xdmf_.emplace_back(collection, grid);
}

void RunOutput::append_series(std::string_view name, std::vector<double> row, std::string_view columns,
                              const std::vector<Quantity>& quantities) {
  const std::string n(name), path = "/series/" + n;
  const bool first = std::find(series_seen_.begin(), series_seen_.end(), n) == series_seen_.end();
  if (first) {
    if (columns.substr(0, 4) != "step")
      throw std::invalid_argument(fmt::format("series '{}': the first column must be 'step'", n));
    series_seen_.push_back(n);
  }
  auto data = std::make_shared<const std::vector<double>>(std::move(row));
  const std::string cols(columns);
  const auto units = std::make_shared<const SeriesUnits>(series_units(columns, quantities, units_));
  const bool si = units_.has_value();
  queue([path, data, cols, units, first, si](H5File& f) {
    f.append_row(path, *data, first ? cols : "");
    if (first) {
      f.set_attribute(path, "units", units->lattice);
      if (si) {
        f.set_attribute(path, "si_units", units->si);
        f.set_attribute(path, "to_si", units->to_si);
      }
    }
  });
}

void RunOutput::write_points(std::string_view collection_sv, long long step, std::vector<double> positions,
                             std::vector<PointColumn> columns) {
  const std::string collection(collection_sv), parent = "/" + collection;
  const std::size_t n = positions.size() / 3;
  if (positions.size() != 3 * n)
    throw std::invalid_argument(fmt::format("write_points '{}': positions are not n x 3", collection));
  register_collection(collection, parent);
  const std::string group = step_group(parent, step);
  auto pos = std::make_shared<const std::vector<double>>(std::move(positions));
  queue([group, pos, n](H5File& f) { f.write<double>(group + "/position", *pos, {n, 3}); });
  units_attributes(group + "/position", Quantity::length);
  XdmfPoints pts{n, group + "/position", 8, {}};
  for (auto& c : columns) {
    if (c.values.size() != n * std::size_t(c.components) || (c.components != 1 && c.components != 3))
      throw std::invalid_argument(
          fmt::format("write_points '{}': column '{}' has the wrong length", collection, c.name));
    const std::string path = group + "/" + c.name;
    std::vector<std::size_t> dims{n};
    if (c.components == 3)
      dims.push_back(3);
    if (c.integer) {
      auto iv = std::make_shared<std::vector<std::int64_t>>(c.values.size());
      for (std::size_t k = 0; k < c.values.size(); ++k)
        (*iv)[k] = static_cast<std::int64_t>(c.values[k]);
      queue([path, iv, dims](H5File& f) { f.write<std::int64_t>(path, *iv, dims); });
    } else {
      auto dv = std::make_shared<const std::vector<double>>(std::move(c.values));
      queue([path, dv, dims](H5File& f) { f.write<double>(path, *dv, dims); });
    }
    if (!c.integer)
      units_attributes(path, c.quantity);
    if (!c.codes.empty()) {
      const std::string codes = c.codes;
      queue([path, codes](H5File& f) { f.set_attribute(path, "codes", codes); });
    }
    pts.attributes.push_back({c.name, path, c.components == 3, 8, c.integer});
  }
  const std::optional<double> time_s = units_ ? std::optional(units_->time_si(double(step))) : std::nullopt;
  queue([group, step, time_s](H5File& f) {
    f.set_attribute(group, "step", static_cast<long long>(step));
    if (time_s)
      f.set_attribute(group, "time_s", *time_s);
  });
  if (n > 0) // ParaView rejects empty point sets
    xdmf_append(collection, group,
                xdmf_grid(fmt::format("{}_{}", collection, step), double(step), pts, std::string(kVisible)));
}

template <class T>
void RunOutput::write_field(std::string_view collection_sv, long long step, const XdmfBlock& layout,
                            const std::vector<FieldColumn<T>>& fields, bool own_file, Stored stored) {
  const std::string collection(collection_sv), parent = "/fields/" + collection;
  const std::size_t count = layout.dims[0] * layout.dims[1] * layout.dims[2];
  const std::vector<std::size_t> shape{layout.dims[2], layout.dims[1], layout.dims[0]};
  register_collection(collection, parent);
  const std::string group = step_group(parent, step);
  const int precision = stored == Stored::float32 ? 4 : stored == Stored::float64 ? 8 : int(sizeof(T));
  // Data: interleave vectors to [nz][ny][nx][3] (every ParaView reader loads them as vectors).
  struct Data {
    std::string name;
    std::vector<T> values;
    std::vector<std::size_t> dims;
    Quantity quantity;
  };
  auto data = std::make_shared<std::vector<Data>>();
  for (const auto& fc : fields) {
    if (fc.components.size() != 1 && fc.components.size() != 3)
      throw std::invalid_argument(
          fmt::format("write_field '{}': '{}' needs 1 or 3 components", collection, fc.name));
    Data d{fc.name, {}, shape, fc.quantity};
    for (const auto& c : fc.components)
      if (c.size() != count)
        throw std::invalid_argument(fmt::format("write_field '{}': '{}' has {} values, the block {}",
                                                collection, fc.name, c.size(), count));
    if (fc.components.size() == 1)
      d.values.assign(fc.components[0].begin(), fc.components[0].end());
    else {
      d.values.resize(3 * count);
      for (std::size_t i = 0; i < count; ++i)
        for (int k = 0; k < 3; ++k)
          d.values[3 * i + std::size_t(k)] = fc.components[std::size_t(k)][i];
      d.dims.push_back(3);
    }
    data->push_back(std::move(d));
  }
  XdmfBlock block = layout;
  block.attributes.clear();
  const std::optional<double> time_s = units_ ? std::optional(units_->time_si(double(step))) : std::nullopt;
  const std::vector<double> first_node{layout.origin[0], layout.origin[1], layout.origin[2]},
      spacing{layout.spacing[0], layout.spacing[1], layout.spacing[2]};
  auto write_all = [data, stored, step, time_s, first_node, spacing, this](H5File& f,
                                                                           const std::string& root) {
    for (const auto& d : *data) {
      const std::string path = root + "/" + d.name;
      f.write<T>(path, d.values, d.dims, stored);
      f.set_attribute(path, "array_order", d.dims.size() == 4 ? kFieldOrderVector : kFieldOrderScalar);
      f.set_attribute(path, "first_node_xyz", first_node);
      f.set_attribute(path, "spacing_xyz", spacing);
      f.set_attribute(path, "units", std::string(lattice_unit(d.quantity)));
      if (units_ && d.quantity != Quantity::dimensionless) {
        f.set_attribute(path, "si_units", std::string(si_unit(d.quantity)));
        f.set_attribute(path, "to_si", units_->scale(d.quantity));
      }
    }
    f.set_attribute(root.empty() ? "/" : root, "step", static_cast<long long>(step));
    if (time_s)
      f.set_attribute(root.empty() ? "/" : root, "time_s", *time_s);
  };
  std::string grid;
  if (own_file) {
    const std::string rel = field_file(collection, step);
    for (const auto& d : *data)
      block.attributes.push_back({d.name, "/" + d.name, d.dims.size() == 4, precision, false});
    grid = xdmf_grid(fmt::format("{}_{}", collection, step), double(step), block, rel);
    try {
      fs::create_directories(folder_.file("fields"));
      auto tmp = folder_.file(rel);
      tmp += ".tmp";
      {
        auto f = H5File::create(tmp);
        write_all(f, "");
        f.set_attribute("/", "xdmf_collection", collection);
        f.set_attribute("/", "xdmf_grid", grid);
        f.close();
      }
      fs::rename(tmp, folder_.file(rel));
    } catch (const std::exception& e) {
      throw OutputError(
          fmt::format("writing '{}' failed at step {}: {}", folder_.file(rel).string(), step, e.what()));
    }
    queue([group, rel](H5File& f) { f.link_external(group, rel, "/"); });
    pending_xdmf_.emplace_back(collection, grid);
  } else {
    for (const auto& d : *data)
      block.attributes.push_back({d.name, group + "/" + d.name, d.dims.size() == 4, precision, false});
    grid = xdmf_grid(fmt::format("{}_{}", collection, step), double(step), block, std::string(kVisible));
    queue([write_all, group](H5File& f) { write_all(f, group); });
    xdmf_append(collection, group, grid);
  }
}

template void RunOutput::write_field<float>(std::string_view, long long, const XdmfBlock&,
                                            const std::vector<FieldColumn<float>>&, bool, Stored);
template void RunOutput::write_field<double>(std::string_view, long long, const XdmfBlock&,
                                             const std::vector<FieldColumn<double>>&, bool, Stored);

void RunOutput::replace_dataset(std::string_view path_sv, std::vector<double> data,
                                std::vector<std::size_t> dims, Quantity quantity,
                                std::string_view description) {
  const std::string path(path_sv), desc(description);
  auto d = std::make_shared<const std::vector<double>>(std::move(data));
  queue([path, d, dims, desc](H5File& f) {
    f.remove(path);
    f.write<double>(path, *d, dims);
    if (!desc.empty())
      f.set_attribute(path, "description", desc);
  });
  units_attributes(path, quantity);
}

void RunOutput::set_attribute(std::string_view object, std::string_view name, std::string text) {
  const std::string o(object), n(name);
  queue([o, n, text](H5File& f) { f.set_attribute(o, n, text); });
}

void RunOutput::set_attribute(std::string_view object, std::string_view name, double value) {
  const std::string o(object), n(name);
  queue([o, n, value](H5File& f) { f.set_attribute(o, n, value); });
}

void RunOutput::commit() {
  if (ops_.empty() && pending_xdmf_.empty())
    return;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    // The shadow is one commit behind: replay the previous commit's writes, then this one's.
    {
      auto f = H5File::open_rw(shadow_);
      for (auto& op : last_ops_)
        op(f);
      for (auto& op : ops_)
        op(f);
      f.close();
    }
    // Swap: run.h5 -> previous (a second name for the same file), shadow -> run.h5 (atomic),
    // previous -> shadow. At every instant run.h5 names a complete file.
    remove_quietly(previous_);
    fs::create_hard_link(visible_, previous_);
    fs::rename(shadow_, visible_);
    fs::rename(previous_, shadow_);
  } catch (const std::exception& e) {
    throw OutputError(
        fmt::format("writing the output to '{}' failed ({}); run.h5 keeps every row written before; "
                    "after fixing the cause, continue with --resume {}",
                    visible_.string(), e.what(), folder_.path().string()));
  }
  last_ops_ = std::move(ops_);
  ops_.clear();
  try {
    for (const auto& [c, grid] : pending_xdmf_) {
      auto& file = xdmf_[c];
      if (!file)
        file = std::make_unique<XdmfSeriesFile>(folder_.file(c + ".xdmf"), c);
      file->append(grid);
    }
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  pending_xdmf_.clear();
  commit_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
