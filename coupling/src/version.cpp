#include "coupling/version.hpp"

#include <fmt/format.h>

#ifndef LBMIX_VERSION
#error "LBMIX_VERSION must be defined by coupling/CMakeLists.txt"
#endif
#ifndef LBMIX_BUILD_TYPE
#define LBMIX_BUILD_TYPE "unknown"
#endif

namespace lbmix::coupling {

const char* version() {
  return LBMIX_VERSION;
}

std::string version_string() {
#if defined(__clang__)
  const std::string compiler =
      fmt::format("Clang {}.{}.{}", __clang_major__, __clang_minor__, __clang_patchlevel__);
#elif defined(__GNUC__)
  const std::string compiler = fmt::format("GCC {}.{}.{}", __GNUC__, __GNUC_MINOR__, __GNUC_PATCHLEVEL__);
#else
  const std::string compiler = "unknown compiler";
#endif
  return fmt::format("lbmix {} ({}, {})", LBMIX_VERSION, LBMIX_BUILD_TYPE, compiler);
}

} // namespace lbmix::coupling
