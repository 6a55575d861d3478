#pragma once
// Reading a TOML case file with complete checking before anything runs (issue 5; style.md
// item 5). The reader hands out typed values with defaults and accepted ranges and remembers
// every key it was asked about. Problems (wrong type, out of range, not one of the choices,
// missing required key) are collected, not thrown, so that one run of the program reports all of
// them; `finish()` then adds every key of the file nobody asked about and throws one InputError
// listing everything. Usage:
//
//   auto cfg = ConfigReader::from_file("case.toml");        // InputError if missing/unparsable
//   double nu = cfg.get_double("fluid.nu", 0.003, 1e-6, 1.0, "lattice");
//   for (std::size_t i = 0, n = cfg.table_count("spheres"); i < n; ++i)
//     r[i] = cfg.get_double(ConfigReader::element("spheres", i, "radius"), {}, 0.5, 1e3, "cells");
//   if (overlap) cfg.add_error("spheres[3].position", "sphere 3 overlaps the wall z = -0.5");
//   cfg.finish();                                           // throws InputError listing all
//   save(cfg.resolved_toml());                              // every key, defaults included
//
// Until finish() returns, a getter whose value has a problem returns the default (or, for a
// required key, the lower bound of its range), so the caller may keep reading but must not act
// on the values. Keys are dotted paths; an element of an array of tables is `name[i]`.
// toml++ is a private dependency: this header does not include it.
#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace lbmix::coupling {

class ConfigReader {
public:
  // Throws InputError naming the file if it is missing, unreadable or not valid TOML (with the
  // line and column of the parse error).
  static ConfigReader from_file(const std::filesystem::path& file);
  // `source_name` stands for the file name in messages.
  static ConfigReader from_string(std::string_view toml_text, std::string source_name = "<string>");

  ConfigReader(ConfigReader&&) noexcept;
  ConfigReader& operator=(ConfigReader&&) noexcept;
  ~ConfigReader();

  // Command-line override "key=value" (value in TOML syntax; a bare word is taken as a string),
  // applied before any getter. Throws InputError if the assignment is malformed.
  void set_override(std::string_view assignment);

  // Typed getters. `def` empty means the key is required. Integer TOML values are accepted
  // where a double is asked for; nothing else converts. Ranges are closed: [min, max].
  double get_double(std::string_view key, std::optional<double> def, double min, double max,
                    std::string_view unit = "");
  long long get_int(std::string_view key, std::optional<long long> def, long long min, long long max,
                    std::string_view unit = "");
  // An integer in [min, max] or the string `word` (returned as nullopt), never required: `def` is
  // the default, nullopt for the word (fluid.prefetch_bytes: bytes or "auto").
  std::optional<long long> get_int_or_word(std::string_view key, std::string_view word,
                                           std::optional<long long> def, long long min, long long max,
                                           std::string_view unit = "");
  bool get_bool(std::string_view key, std::optional<bool> def);
  std::string get_string(std::string_view key, std::optional<std::string> def);
  // A string that must be one of `choices`.
  std::string get_choice(std::string_view key, std::optional<std::string> def,
                         const std::vector<std::string>& choices);
  // An enumerated choice mapped to a value type (style.md item 6: enumerated method choices).
  template <class E>
  E get_enum(std::string_view key, std::optional<E> def, const std::vector<std::pair<std::string, E>>& map);
  // An array of three numbers, each within [min, max].
  std::array<double, 3> get_vec3(std::string_view key, std::optional<std::array<double, 3>> def, double min,
                                 double max, std::string_view unit = "");
  // An array of numbers, each within [min, max], whose length is a multiple of `multiple_of` (e.g.
  // 2 for a list of [start, end] windows written flat).
  std::vector<double> get_double_list(std::string_view key, std::optional<std::vector<double>> def,
                                      double min, double max, std::size_t multiple_of = 1,
                                      std::string_view unit = "");
  // Number of tables in the array of tables `key` ([[key]] in TOML); 0 if absent. Marks `key`
  // as known; the keys inside each element must still be asked for.
  std::size_t table_count(std::string_view key);
  // Whether the file (or an override) sets `key`. Does not mark it as known.
  bool has(std::string_view key) const;
  // Whether a command-line override set `key`.
  bool overridden(std::string_view key) const;
  // Marks `key` as known without reading or recording it: a value that another key replaces (the
  // file's fluid.tau where the command line sets fluid.nu).
  void ignore(std::string_view key);

  // `element("spheres", 2, "radius")` is "spheres[2].radius".
  static std::string element(std::string_view array, std::size_t index, std::string_view key);

  // A problem found by the caller (e.g. a sphere overlapping a wall, tau <= 0.5 after unit
  // conversion); reported by finish() with the others. The message should name the key.
  void add_error(std::string_view key, std::string_view message);

  // Adds an "unknown key" problem for every key of the file that no getter asked about (with a
  // "did you mean" suggestion where a known key is close), then throws one InputError listing
  // every problem, each on its own line and prefixed with the file name. Returns if there are none.
  void finish();
  // The problems found so far (without the unknown keys, which finish() adds).
  const std::vector<std::string>& problems() const;
  const std::string& source_name() const;

  // Every key that was asked for, with its effective value (file, override or default), as TOML
  // text with a header comment naming the source file. Save it with the results.
  std::string resolved_toml() const;

private:
  struct Impl;
  explicit ConfigReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

template <class E>
E ConfigReader::get_enum(std::string_view key, std::optional<E> def,
                         const std::vector<std::pair<std::string, E>>& map) {
  std::vector<std::string> names;
  std::optional<std::string> def_name;
  for (const auto& [name, value] : map) {
    names.push_back(name);
    if (def && value == *def)
      def_name = name;
  }
  const std::string chosen = get_choice(key, def_name, names);
  for (const auto& [name, value] : map)
    if (name == chosen)
      return value;
  return def ? *def : map.front().second; // only reached after a recorded problem
}

} // namespace lbmix::coupling
