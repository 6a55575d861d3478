#include "coupling/io/flat_json.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <stdexcept>

namespace lbmix::coupling {

std::string quoted_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
    case '"':
      out += "\\\"";
      break;
    case '\\':
      out += "\\\\";
      break;
    case '\n':
      out += "\\n";
      break;
    case '\t':
      out += "\\t";
      break;
    default:
      if (static_cast<unsigned char>(c) < 0x20)
        out += fmt::format("\\u{:04x}", static_cast<int>(c));
      else
        out += c;
    }
  }
  return out + "\"";
}

namespace {

// JSON has no NaN or infinity; they are written as null so that readers fail loudly on use.
std::string number(double v) {
  return std::isfinite(v) ? fmt::format("{:.17g}", v) : "null";
}

struct ValueWriter {
  std::string operator()(double v) const { return number(v); }
  std::string operator()(long long v) const { return fmt::format("{}", v); }
  std::string operator()(bool v) const { return v ? "true" : "false"; }
  std::string operator()(const std::string& v) const { return quoted_string(v); }
  std::string operator()(const std::vector<double>& v) const {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i)
      out += (i ? ", " : "") + number(v[i]);
    return out + "]";
  }
};
} // namespace

void FlatJson::put(const std::string& key, Value v) {
  for (auto& [k, old] : entries_)
    if (k == key) {
      old = std::move(v);
      return;
    }
  entries_.emplace_back(key, std::move(v));
}

std::string FlatJson::dump() const {
  std::string out = "{\n";
  for (std::size_t i = 0; i < entries_.size(); ++i)
    out += fmt::format("  {}: {}{}\n", quoted_string(entries_[i].first),
                       std::visit(ValueWriter{}, entries_[i].second), i + 1 < entries_.size() ? "," : "");
  return out + "}\n";
}

void FlatJson::write(const std::filesystem::path& path) const {
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream os(tmp);
    if (!os)
      throw std::runtime_error(fmt::format("cannot write JSON file '{}'", path.string()));
    os << dump();
    if (!os)
      throw std::runtime_error(fmt::format("error while writing JSON file '{}'", path.string()));
  }
  std::filesystem::rename(tmp, path);
}

} // namespace lbmix::coupling
