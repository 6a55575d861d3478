#include "lbm/aligned_buffer.hpp"

#include <fstream>
#include <sstream>
#include <string>

namespace lbmix::lbm {

std::size_t anon_huge_page_bytes() {
  std::ifstream in("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("AnonHugePages:", 0) != 0)
      continue;
    std::istringstream fields(line.substr(14));
    std::size_t kib = 0;
    fields >> kib;
    return kib * 1024;
  }
  return 0;
}

} // namespace lbmix::lbm
