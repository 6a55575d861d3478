#include "coupling/io/config.hpp"

#include "coupling/io/flat_json.hpp"

#include "coupling/errors.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace lbmix::coupling {

namespace {

// One step of a key path: a table key, optionally followed by an array index ("spheres[2]").
struct Segment {
  std::string name;
  std::optional<std::size_t> index;
};

// Splits "a.b[2].c" into {a}, {b,2}, {c}. Throws InputError on a malformed key: keys come from
// the program (getters) or the command line (overrides), and both deserve a clear message.
std::vector<Segment> split_key(std::string_view key) {
  std::vector<Segment> out;
  std::size_t pos = 0;
  while (pos <= key.size()) {
    const std::size_t dot = key.find('.', pos);
    std::string_view part =
        key.substr(pos, dot == std::string_view::npos ? std::string_view::npos : dot - pos);
    Segment seg;
    if (const auto br = part.find('['); br != std::string_view::npos) {
      if (part.back() != ']' || br + 2 > part.size() - 1)
        throw InputError(fmt::format("malformed key '{}'", key));
      const std::string digits(part.substr(br + 1, part.size() - br - 2));
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        throw InputError(fmt::format("malformed index in key '{}'", key));
      seg.index = std::stoull(digits);
      part = part.substr(0, br);
    }
    if (part.empty())
      throw InputError(fmt::format("malformed key '{}'", key));
    seg.name = std::string(part);
    out.push_back(std::move(seg));
    if (dot == std::string_view::npos)
      break;
    pos = dot + 1;
  }
  return out;
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
  case toml::node_type::table:
    return "a table";
  case toml::node_type::array:
    return "an array";
  case toml::node_type::string:
    return "a string";
  case toml::node_type::integer:
    return "an integer";
  case toml::node_type::floating_point:
    return "a float";
  case toml::node_type::boolean:
    return "a boolean";
  case toml::node_type::date:
    return "a date";
  case toml::node_type::time:
    return "a time";
  case toml::node_type::date_time:
    return "a date-time";
  default:
    return "nothing";
  }
}

// The value as written in TOML, for messages.
std::string show(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](const auto& v) {
    if constexpr (toml::is_table<decltype(v)>)
      os << "{...}";
    else if constexpr (toml::is_array<decltype(v)>)
      os << toml::toml_formatter{v, toml::format_flags::none};
    else if constexpr (toml::is_string<decltype(v)>)
      os << '"' << v.get() << '"';
    else if constexpr (toml::is_floating_point<decltype(v)>)
      os << fmt::format("{}", v.get());
    else
      os << v;
  });
  return os.str();
}

std::string range_text(double min, double max, std::string_view unit) {
  return fmt::format("[{}, {}]{}{}", min, max, unit.empty() ? "" : " ", unit);
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

// ---- TOML text of the resolved configuration --------------------------------------------------
// Written by hand rather than with toml++'s formatter so that floats come out in their shortest
// round-trip form (0.003, not 0.0030000000000000001).

std::string toml_key(std::string_view k) {
  const bool bare =
      !k.empty() && k.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-") ==
                        std::string_view::npos;
  return bare ? std::string(k) : fmt::format("\"{}\"", k);
}

std::string toml_string(std::string_view v) {
  return quoted_string(v);
}

std::string toml_double(double v) {
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eE") == std::string::npos)
    s += ".0"; // keep it a float in TOML
  return s;
}

std::string toml_value(const toml::node& n) {
  if (const auto* f = n.as_floating_point())
    return toml_double(f->get());
  if (const auto* i = n.as_integer())
    return fmt::format("{}", i->get());
  if (const auto* b = n.as_boolean())
    return b->get() ? "true" : "false";
  if (const auto* s = n.as_string())
    return toml_string(s->get());
  if (const auto* a = n.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i)
      out += (i ? ", " : "") + toml_value(*a->get(i));
    return out + "]";
  }
  return "\"?\"";
}

// Leaves of `t` first (TOML requires them before any sub-table header), then sub-tables and
// arrays of tables, each under its full dotted header.
void emit_table(std::string& out, const toml::table& t, const std::string& path) {
  for (auto&& [k, v] : t)
    if (!v.is_table() && !(v.is_array() && !v.as_array()->empty() && v.as_array()->is_array_of_tables()))
      out += fmt::format("{} = {}\n", toml_key(k.str()), toml_value(v));
  for (auto&& [k, v] : t) {
    const std::string p = path.empty() ? toml_key(k.str()) : path + "." + toml_key(k.str());
    if (const auto* sub = v.as_table()) {
      out += fmt::format("\n[{}]\n", p);
      emit_table(out, *sub, p);
    } else if (const auto* a = v.as_array(); a != nullptr && !a->empty() && a->is_array_of_tables()) {
      for (std::size_t i = 0; i < a->size(); ++i) {
        out += fmt::format("\n[[{}]]\n", p);
        emit_table(out, *a->get_as<toml::table>(i), p);
      }
    }
  }
}

// Copies any node into table `t` under `k` (visit yields the concrete, copyable node type).
void assign(toml::table& t, const std::string& k, const toml::node& n) {
  n.visit([&](const auto& v) { t.insert_or_assign(k, v); });
}

} // namespace

struct ConfigReader::Impl {
  std::string source;
  toml::table root;
  std::set<std::string> asked;
  std::set<std::string> overridden;
  toml::table resolved;
  std::vector<std::string> problems;

  // Where a problem with `key` (at node `n`, may be null) is: "case.toml:12" or the override.
  std::string where(const std::string& key, const toml::node* n) const {
    if (overridden.count(key))
      return fmt::format("{} (command-line override)", source);
    if (n != nullptr && n->source().begin.line > 0)
      return fmt::format("{}:{}", source, n->source().begin.line);
    return source;
  }

  // The numbers of the array `n` if it is one of numbers, `size_ok` of its size and each in
  // [min, max]; otherwise the problem is reported and nothing returned.
  template <class SizeOk>
  std::optional<std::vector<double>> numbers(const std::string& key, const toml::node* n,
                                             const std::string& what, SizeOk&& size_ok, double min,
                                             double max) {
    const auto* a = n->as_array();
    std::vector<double> got;
    bool ok = a != nullptr && size_ok(a->size());
    for (std::size_t i = 0; ok && i < a->size(); ++i) {
      if (const auto* f = a->get(i)->as_floating_point())
        got.push_back(f->get());
      else if (const auto* k = a->get(i)->as_integer())
        got.push_back(static_cast<double>(k->get()));
      else
        ok = false;
    }
    if (!ok) {
      problem(key, n, fmt::format("{} = {} has the wrong type: expected {}", key, show(*n), what));
      return std::nullopt;
    }
    for (double g : got)
      if (!(g >= min && g <= max)) {
        problem(key, n, fmt::format("{} = {} is out of range; accepted {}", key, show(*n), what));
        return std::nullopt;
      }
    return got;
  }

  void problem(const std::string& key, const toml::node* n, const std::string& text) {
    problems.push_back(fmt::format("{}: {}", where(key, n), text));
  }

  // The node at `key`, or null. A non-table on the way is a problem (reported once per key).
  const toml::node* find(const std::string& key, bool report) {
    const toml::node* n = &root;
    std::string path;
    for (const auto& seg : split_key(key)) {
      const auto* t = n->as_table(); // `path` names n here
      if (t == nullptr) {
        if (report)
          problem(key, n,
                  fmt::format("'{}' is {}, not a table, so '{}' cannot be set", path, type_name(*n), key));
        return nullptr;
      }
      path += (path.empty() ? "" : ".") + seg.name;
      n = t->get(seg.name);
      if (n == nullptr)
        return nullptr;
      if (seg.index) {
        path += fmt::format("[{}]", *seg.index);
        const auto* a = n->as_array();
        if (a == nullptr || *seg.index >= a->size())
          return nullptr;
        n = a->get(*seg.index);
      }
    }
    return n;
  }

  // Table (inside `top`) that holds the last segment of `key`, created on the way as needed;
  // arrays of tables grow to the requested index.
  static toml::table& parent_table(toml::table& top, const std::vector<Segment>& segs) {
    toml::table* t = &top;
    for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
      const auto& seg = segs[i];
      if (seg.index) {
        auto* a = t->get_as<toml::array>(seg.name);
        if (a == nullptr) {
          t->insert_or_assign(seg.name, toml::array{});
          a = t->get_as<toml::array>(seg.name);
        }
        while (a->size() <= *seg.index)
          a->push_back(toml::table{});
        t = a->get_as<toml::table>(*seg.index);
      } else {
        auto* sub = t->get_as<toml::table>(seg.name);
        if (sub == nullptr) {
          t->insert_or_assign(seg.name, toml::table{});
          sub = t->get_as<toml::table>(seg.name);
        }
        t = sub;
      }
    }
    return *t;
  }

  template <class T>
  void record(const std::string& key, T&& value) {
    const auto segs = split_key(key);
    parent_table(resolved, segs).insert_or_assign(segs.back().name, std::forward<T>(value));
  }

  // Looks `key` up and marks it as asked. Returns null if absent (recording a "missing" problem
  // when there is no default, described by `what`).
  const toml::node* lookup(const std::string& key, bool has_default, const std::string& what) {
    asked.insert(key);
    const toml::node* n = find(key, true);
    if (n == nullptr && !has_default)
      problem(key, nullptr, fmt::format("missing required key {} ({})", key, what));
    return n;
  }

  // Unknown keys: everything in the file that is not asked and has no asked key below it.
  bool asked_below(const std::string& p) const {
    for (auto it = asked.lower_bound(p); it != asked.end() && it->compare(0, p.size(), p) == 0; ++it)
      if (it->size() == p.size() || (*it)[p.size()] == '.' || (*it)[p.size()] == '[')
        return true;
    return false;
  }

  void unknown(const std::string& p, const toml::node& n) {
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, p.size() / 4) + 1;
    for (const auto& k : asked)
      if (const auto d = edit_distance(p, k); d < best_d) {
        best_d = d;
        best = k;
      }
    problem(
        p, &n,
        fmt::format("unknown key '{}'{}", p, best.empty() ? "" : fmt::format(" (did you mean '{}'?)", best)));
  }

  void walk(const toml::table& t, const std::string& prefix) {
    for (auto&& [k, v] : t) {
      const std::string p = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
      if (!asked_below(p)) {
        unknown(p, v);
        continue;
      }
      if (const auto* sub = v.as_table())
        walk(*sub, p);
      else if (const auto* a = v.as_array();
               a != nullptr && asked.count(p) && !a->empty() && a->is_array_of_tables())
        for (std::size_t i = 0; i < a->size(); ++i) {
          const std::string pi = fmt::format("{}[{}]", p, i);
          if (asked_below(pi))
            walk(*a->get_as<toml::table>(i), pi);
          else
            unknown(pi, *a->get(i));
        }
    }
  }
};

ConfigReader::ConfigReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ConfigReader::ConfigReader(ConfigReader&&) noexcept = default;
ConfigReader& ConfigReader::operator=(ConfigReader&&) noexcept = default;
ConfigReader::~ConfigReader() = default;

ConfigReader ConfigReader::from_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(
        fmt::format("configuration file '{}' does not exist or is not a regular file", file.string()));
  auto impl = std::make_unique<Impl>();
  impl->source = file.string();
  try {
    impl->root = toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", file.string(), e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  return ConfigReader(std::move(impl));
}

ConfigReader ConfigReader::from_string(std::string_view text, std::string source_name) {
  auto impl = std::make_unique<Impl>();
  impl->source = std::move(source_name);
  try {
    impl->root = toml::parse(text, impl->source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: TOML syntax error: {}", impl->source, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  return ConfigReader(std::move(impl));
}

void ConfigReader::set_override(std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos)
    throw InputError(fmt::format("override '{}' must be of the form key=value", assignment));
  auto trim = [](std::string_view s) {
    const auto b = s.find_first_not_of(" \t");
    const auto e = s.find_last_not_of(" \t");
    return b == std::string_view::npos ? std::string_view{} : s.substr(b, e - b + 1);
  };
  const std::string key(trim(assignment.substr(0, eq)));
  const std::string text(trim(assignment.substr(eq + 1)));
  if (key.empty() || text.empty())
    throw InputError(fmt::format("override '{}' must be of the form key=value", assignment));
  const auto segs = split_key(key);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + text);
  } catch (const toml::parse_error&) {
    parsed.insert_or_assign("v", text); // a bare word: take it as a string
  }
  assign(Impl::parent_table(impl_->root, segs), segs.back().name, *parsed.get("v"));
  impl_->overridden.insert(key);
}

double ConfigReader::get_double(std::string_view key_sv, std::optional<double> def, double min, double max,
                                std::string_view unit) {
  const std::string key(key_sv);
  const toml::node* n = impl_->lookup(key, def.has_value(), "a number in " + range_text(min, max, unit));
  double v = def.value_or(min);
  if (n != nullptr) {
    if (const auto* f = n->as_floating_point())
      v = f->get();
    else if (const auto* i = n->as_integer())
      v = static_cast<double>(i->get());
    else {
      impl_->problem(key, n,
                     fmt::format("{} = {} has the wrong type: expected a number in {}, got {}", key, show(*n),
                                 range_text(min, max, unit), type_name(*n)));
      return v;
    }
    // Written so that NaN fails too.
    if (!(v >= min && v <= max)) {
      impl_->problem(
          key, n,
          fmt::format("{} = {} is out of range; accepted {}", key, show(*n), range_text(min, max, unit)));
      return def.value_or(min);
    }
  }
  if (n != nullptr || def)
    impl_->record(key, v);
  return v;
}

long long ConfigReader::get_int(std::string_view key_sv, std::optional<long long> def, long long min,
                                long long max, std::string_view unit) {
  const std::string key(key_sv);
  const std::string range = fmt::format("[{}, {}]{}{}", min, max, unit.empty() ? "" : " ", unit);
  const toml::node* n = impl_->lookup(key, def.has_value(), "an integer in " + range);
  long long v = def.value_or(min);
  if (n != nullptr) {
    const auto* i = n->as_integer();
    if (i == nullptr) {
      impl_->problem(key, n,
                     fmt::format("{} = {} has the wrong type: expected an integer in {}, got {}", key,
                                 show(*n), range, type_name(*n)));
      return v;
    }
    v = i->get();
    if (v < min || v > max) {
      impl_->problem(key, n, fmt::format("{} = {} is out of range; accepted {}", key, v, range));
      return def.value_or(min);
    }
  }
  if (n != nullptr || def)
    impl_->record(key, static_cast<int64_t>(v));
  return v;
}

std::optional<long long> ConfigReader::get_int_or_word(std::string_view key_sv, std::string_view word,
                                                       std::optional<long long> def, long long min,
                                                       long long max, std::string_view unit) {
  const std::string key(key_sv);
  const std::string accepted =
      fmt::format("an integer in [{}, {}]{}{} or \"{}\"", min, max, unit.empty() ? "" : " ", unit, word);
  const toml::node* n = impl_->lookup(key, true, accepted);
  std::optional<long long> v = def;
  if (n != nullptr) {
    if (const auto* str = n->as_string(); str != nullptr && str->get() == word)
      v = std::nullopt;
    else if (const auto* i = n->as_integer(); i != nullptr && i->get() >= min && i->get() <= max)
      v = i->get();
    else {
      impl_->problem(key, n,
                     n->as_integer() != nullptr
                         ? fmt::format("{} = {} is out of range; accepted {}", key, show(*n), accepted)
                     : n->as_string() != nullptr
                         ? fmt::format("{} = {} is not accepted: expected {}", key, show(*n), accepted)
                         : fmt::format("{} = {} has the wrong type: expected {}, got {}", key, show(*n),
                                       accepted, type_name(*n)));
      return def;
    }
  }
  if (v)
    impl_->record(key, static_cast<int64_t>(*v));
  else
    impl_->record(key, std::string(word));
  return v;
}

bool ConfigReader::get_bool(std::string_view key_sv, std::optional<bool> def) {
  const std::string key(key_sv);
  const toml::node* n = impl_->lookup(key, def.has_value(), "true or false");
  bool v = def.value_or(false);
  if (n != nullptr) {
    const auto* b = n->as_boolean();
    if (b == nullptr) {
      impl_->problem(key, n,
                     fmt::format("{} = {} has the wrong type: expected true or false, got {}", key, show(*n),
                                 type_name(*n)));
      return v;
    }
    v = b->get();
  }
  if (n != nullptr || def)
    impl_->record(key, v);
  return v;
}

std::string ConfigReader::get_string(std::string_view key_sv, std::optional<std::string> def) {
  const std::string key(key_sv);
  const toml::node* n = impl_->lookup(key, def.has_value(), "a string");
  std::string v = def.value_or("");
  if (n != nullptr) {
    const auto* s = n->as_string();
    if (s == nullptr) {
      impl_->problem(
          key, n,
          fmt::format("{} = {} has the wrong type: expected a string, got {}", key, show(*n), type_name(*n)));
      return v;
    }
    v = s->get();
  }
  if (n != nullptr || def)
    impl_->record(key, v);
  return v;
}

std::string ConfigReader::get_choice(std::string_view key_sv, std::optional<std::string> def,
                                     const std::vector<std::string>& choices) {
  const std::string key(key_sv);
  std::string list;
  for (const auto& c : choices)
    list += (list.empty() ? "\"" : ", \"") + c + "\"";
  const toml::node* n = impl_->lookup(key, def.has_value(), "one of " + list);
  std::string v = def.value_or(choices.empty() ? std::string{} : choices.front());
  if (n != nullptr) {
    const auto* s = n->as_string();
    if (s == nullptr) {
      impl_->problem(key, n,
                     fmt::format("{} = {} has the wrong type: expected one of {}, got {}", key, show(*n),
                                 list, type_name(*n)));
      return v;
    }
    if (std::find(choices.begin(), choices.end(), s->get()) == choices.end()) {
      impl_->problem(key, n, fmt::format("{} = {} is not one of {}", key, show(*n), list));
      return v;
    }
    v = s->get();
  }
  if (n != nullptr || def)
    impl_->record(key, v);
  return v;
}

std::array<double, 3> ConfigReader::get_vec3(std::string_view key_sv,
                                             std::optional<std::array<double, 3>> def, double min, double max,
                                             std::string_view unit) {
  const std::string key(key_sv);
  const std::string what = "an array of 3 numbers, each in " + range_text(min, max, unit);
  const toml::node* n = impl_->lookup(key, def.has_value(), what);
  std::array<double, 3> v = def.value_or(std::array<double, 3>{min, min, min});
  if (n != nullptr) {
    const auto got = impl_->numbers(
        key, n, what, [](std::size_t size) { return size == 3; }, min, max);
    if (!got)
      return v;
    std::copy(got->begin(), got->end(), v.begin());
  }
  if (n != nullptr || def)
    impl_->record(key, toml::array{v[0], v[1], v[2]});
  return v;
}

std::vector<double> ConfigReader::get_double_list(std::string_view key_sv,
                                                  std::optional<std::vector<double>> def, double min,
                                                  double max, std::size_t multiple_of,
                                                  std::string_view unit) {
  const std::string key(key_sv);
  const std::string what =
      fmt::format("an array of numbers{}, each in {}",
                  multiple_of > 1 ? fmt::format(" (a multiple of {} of them)", multiple_of) : std::string(),
                  range_text(min, max, unit));
  const toml::node* n = impl_->lookup(key, def.has_value(), what);
  std::vector<double> v = def.value_or(std::vector<double>{});
  if (n != nullptr) {
    auto got = impl_->numbers(
        key, n, what, [&](std::size_t size) { return multiple_of < 2 || size % multiple_of == 0; }, min, max);
    if (!got)
      return v;
    v = std::move(*got);
  }
  if (n != nullptr || def) {
    toml::array arr;
    for (double x : v)
      arr.push_back(x);
    impl_->record(key, std::move(arr));
  }
  return v;
}

std::size_t ConfigReader::table_count(std::string_view key_sv) {
  const std::string key(key_sv);
  const toml::node* n = impl_->lookup(key, true, "");
  if (n == nullptr)
    return 0;
  const auto* a = n->as_array();
  if (a == nullptr || (!a->empty() && !a->is_array_of_tables())) {
    impl_->problem(key, n,
                   fmt::format("{} has the wrong type: expected an array of tables ([[{}]]), got {}", key,
                               key, type_name(*n)));
    return 0;
  }
  const auto segs = split_key(key);
  auto& parent = Impl::parent_table(impl_->resolved, segs);
  if (parent.get_as<toml::array>(segs.back().name) == nullptr)
    parent.insert_or_assign(segs.back().name, toml::array{});
  auto* out = parent.get_as<toml::array>(segs.back().name);
  while (out->size() < a->size())
    out->push_back(toml::table{});
  return a->size();
}

bool ConfigReader::has(std::string_view key) const {
  return const_cast<Impl&>(*impl_).find(std::string(key), false) != nullptr;
}

bool ConfigReader::overridden(std::string_view key) const {
  return impl_->overridden.count(std::string(key)) > 0;
}

void ConfigReader::ignore(std::string_view key) {
  impl_->asked.insert(std::string(key));
}

std::string ConfigReader::element(std::string_view array, std::size_t index, std::string_view key) {
  return fmt::format("{}[{}].{}", array, index, key);
}

void ConfigReader::add_error(std::string_view key, std::string_view message) {
  const std::string k(key);
  const toml::node* n = k.empty() ? nullptr : impl_->find(k, false);
  impl_->problem(k, n, std::string(message));
}

void ConfigReader::finish() {
  impl_->walk(impl_->root, "");
  const auto& p = impl_->problems;
  if (p.empty())
    return;
  std::string msg =
      fmt::format("{} problem{} in the configuration {}:", p.size(), p.size() == 1 ? "" : "s", impl_->source);
  for (const auto& line : p)
    msg += "\n  " + line;
  throw InputError(msg);
}

const std::vector<std::string>& ConfigReader::problems() const {
  return impl_->problems;
}
const std::string& ConfigReader::source_name() const {
  return impl_->source;
}

std::string ConfigReader::resolved_toml() const {
  std::ostringstream os;
  os << "# Resolved configuration: every key the program read, with its effective value\n"
     << "# (from " << impl_->source << ", command-line overrides, or the default).\n";
  for (const auto& k : impl_->overridden)
    os << "# overridden on the command line: " << k << "\n";
  std::string body;
  emit_table(body, impl_->resolved, "");
  return os.str() + body;
}

} // namespace lbmix::coupling
