#include "lbm/config.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace lbmix::lbm {

std::string_view to_string(CollisionKind k) {
  switch (k) {
  case CollisionKind::BGK:
    return "bgk";
  case CollisionKind::TRT:
    return "trt";
  case CollisionKind::MRT:
    return "mrt";
  }
  return "?";
}

CollisionKind collision_from_string(std::string_view name) {
  if (name == "bgk")
    return CollisionKind::BGK;
  if (name == "trt")
    return CollisionKind::TRT;
  if (name == "mrt")
    return CollisionKind::MRT;
  throw std::invalid_argument(
      fmt::format("collision operator '{}' is unknown; accepted: bgk, trt, mrt", name));
}

void validate(const LatticeConfig& cfg) {
  static constexpr const char* axis_name[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (cfg.size[a] < 1)
      throw std::invalid_argument(
          fmt::format("lattice size along {} is {}; accepted: >= 1", axis_name[a], cfg.size[a]));
    const bool lo = cfg.boundaries.faces[2 * a].type == FaceType::Periodic;
    const bool hi = cfg.boundaries.faces[2 * a + 1].type == FaceType::Periodic;
    if (lo != hi)
      throw std::invalid_argument(fmt::format(
          "the two {} faces must be both periodic or both walls (one periodic face alone has no partner)",
          axis_name[a]));
  }
  if ((cfg.prefetch_bytes < 0 && cfg.prefetch_bytes != prefetch_auto) ||
      cfg.prefetch_bytes > max_prefetch_bytes)
    throw std::invalid_argument(fmt::format("prefetch distance = {} bytes; accepted: 0 (none) to {}, or "
                                            "{} (auto: tuned from the step's timings)",
                                            cfg.prefetch_bytes, max_prefetch_bytes, prefetch_auto));
  const auto& c = cfg.collision;
  if (!(c.tau > 0.5) || !std::isfinite(c.tau))
    throw std::invalid_argument(
        fmt::format("relaxation time tau = {} gives a viscosity <= 0; accepted: tau > 0.5", c.tau));
  if (c.kind != CollisionKind::BGK && !(c.magic > 0.0 && std::isfinite(c.magic)))
    throw std::invalid_argument(
        fmt::format("TRT magic parameter = {}; accepted: > 0 (3/16 or 1/4 usual)", c.magic));
  if (c.kind == CollisionKind::MRT) {
    const double rates[] = {c.mrt.s_e, c.mrt.s_eps, c.mrt.s_q, c.mrt.s_pi, c.mrt.s_m};
    static constexpr const char* names[] = {"s_e", "s_eps", "s_q", "s_pi", "s_m"};
    for (int k = 0; k < 5; ++k)
      if (!(rates[k] > 0.0 && rates[k] < 2.0) && !((k == 2 || k == 4) && rates[k] == 0.0))
        throw std::invalid_argument(
            fmt::format("MRT rate {} = {}; accepted: 0 < s < 2{}", names[k], rates[k],
                        (k == 2 || k == 4) ? " (or 0: from the magic parameter)" : ""));
  }
}

} // namespace lbmix::lbm
