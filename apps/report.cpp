#include "coupling/flat_json.hpp"
#include "subcommands.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace lbmix::apps {

void report_figures(const std::string& title, const std::vector<std::pair<std::string, double>>& figures,
                    const std::string& json_path, const std::vector<std::pair<std::string, std::string>>& extra) {
  std::size_t width = 8;
  for (const auto& [k, v] : figures)
    width = std::max(width, k.size());
  fmt::print("\n{}\n{}\n", title, std::string(width + 16, '-'));
  for (const auto& [k, v] : extra)
    fmt::print("{:<{}}  {}\n", k, width, v);
  for (const auto& [k, v] : figures)
    fmt::print("{:<{}}  {:>14.6g}\n", k, width, v);
  if (json_path.empty())
    return;
  coupling::FlatJson json;
  for (const auto& [k, v] : extra)
    json.set(k, v);
  for (const auto& [k, v] : figures)
    json.set(k, v);
  json.write(json_path);
  fmt::print("figures written to {}\n", json_path);
}

} // namespace lbmix::apps
