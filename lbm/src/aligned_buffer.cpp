#include "lbm/aligned_buffer.hpp"

#include <fstream>
#include <sstream>
#include <string>
#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace lbmix::lbm {

void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  (void)madvise(p, bytes, MADV_HUGEPAGE); // advice only: on failure the pages stay small
#else
  (void)p;
  (void)bytes;
#endif
}

std::size_t anon_huge_page_bytes() {
  const std::string key = "AnonHugePages:";
  std::ifstream in("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key, 0) != 0)
      continue;
    std::istringstream fields(line.substr(key.size()));
    std::size_t kib = 0;
    fields >> kib;
    return kib * 1024;
  }
  return 0;
}

} // namespace lbmix::lbm
