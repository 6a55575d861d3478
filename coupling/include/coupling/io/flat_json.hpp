#pragma once
// Flat JSON documents: the `--json FILE` contract of every subcommand (design.md) is a single
// object of scalar keys (numbers, strings, booleans) plus, where a figure is a time series,
// arrays of numbers. No nesting is needed, so no JSON library is pulled in.
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace lbmix::coupling {

// A string as a double-quoted literal with ", \\, newline, tab and control characters escaped
// (the same rules serve JSON and TOML basic strings).
std::string quoted_string(std::string_view s);

class FlatJson {
public:
  using Value = std::variant<double, long long, bool, std::string, std::vector<double>>;

  void set(const std::string& key, double v) { put(key, v); }
  void set(const std::string& key, int v) { put(key, static_cast<long long>(v)); }
  void set(const std::string& key, long long v) { put(key, v); }
  void set(const std::string& key, bool v) { put(key, v); }
  void set(const std::string& key, const char* v) { put(key, std::string(v)); }
  void set(const std::string& key, std::string v) { put(key, std::move(v)); }
  void set(const std::string& key, std::vector<double> v) { put(key, std::move(v)); }

  const std::vector<std::pair<std::string, Value>>& entries() const { return entries_; }
  std::string dump() const;
  // Writes to a temporary file beside `path` and renames it over, so that a crash never leaves
  // a half-written file. Throws std::runtime_error naming the path on failure.
  void write(const std::filesystem::path& path) const;

private:
  void put(const std::string& key, Value v);
  std::vector<std::pair<std::string, Value>> entries_;
};

} // namespace lbmix::coupling
