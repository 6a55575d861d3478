#pragma once
// A cache-line aligned, uninitialised array. Uninitialised on purpose: the owner touches the
// memory first from the OpenMP threads that later work on it (first-touch page placement).
//
// Arrays of 4 MiB and more (the lattice's populations, velocity and force) start on a 2 MiB
// boundary, span whole 2 MiB pages, and ask the kernel for transparent huge pages (madvise
// MADV_HUGEPAGE: Debian's default THP mode "madvise" backs nothing else with them). One TLB entry
// then covers 2 MiB instead of 4 KiB: the step's 19 population streams and the IB's scattered
// support rows (a sphere's box touches a page per row and array with 4 KiB pages) walk the page
// tables 512 times less often, and a first touch faults once per 2 MiB. Where THP is off
// ("never", or not Linux) the request is a no-op and the array is the same, on small pages.
#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>

namespace lbmix::lbm {

// Asks the kernel to back [p, p + bytes) with transparent huge pages (madvise MADV_HUGEPAGE); a
// no-op where that is not available. Pre: p and bytes multiples of 2 MiB.
void advise_huge_pages(void* p, std::size_t bytes);

template <class T>
class AlignedBuffer {
public:
  AlignedBuffer() = default;
  explicit AlignedBuffer(std::size_t n) : size_(n) {
    if (n == 0)
      return;
    const std::size_t raw = n * sizeof(T);
    const std::size_t align = raw >= kHugeThreshold ? kHugePage : alignment;
    const std::size_t bytes = ((raw + align - 1) / align) * align;
    data_.reset(static_cast<T*>(std::aligned_alloc(align, bytes)));
    if (!data_)
      throw std::bad_alloc();
    if (align == kHugePage)
      advise_huge_pages(data_.get(), bytes);
  }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

  static constexpr std::size_t alignment = 64;
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;      // x86-64's PMD page
  static constexpr std::size_t kHugeThreshold = std::size_t(4) << 20; // smaller: 64-byte aligned

private:
  struct Free {
    void operator()(T* p) const { std::free(p); }
  };
  std::unique_ptr<T[], Free> data_;
  std::size_t size_ = 0;
};

// The bytes of this process's anonymous memory the kernel backs with transparent huge pages now
// (AnonHugePages of /proc/self/smaps_rollup); 0 where that is unknown (not Linux, no procfs).
std::size_t anon_huge_page_bytes();

} // namespace lbmix::lbm
