#include "lbm/aligned_buffer.hpp"

#include <cstdint>
#include <gtest/gtest.h>

using namespace lbmix::lbm;

namespace {
std::uintptr_t address(const void* p) {
  return reinterpret_cast<std::uintptr_t>(p);
}
} // namespace

// Small arrays keep the cache-line alignment; from 4 MiB on, arrays start on a 2 MiB page boundary
// (so that transparent huge pages can back them from their first element, aligned_buffer.hpp).
TEST(AlignedBuffer, SmallArraysStartOnACacheLine) {
  for (std::size_t n : {std::size_t(1), std::size_t(7), std::size_t(1000), (std::size_t(4) << 20) / 8 - 1}) {
    AlignedBuffer<double> b(n);
    ASSERT_NE(b.data(), nullptr);
    EXPECT_EQ(address(b.data()) % AlignedBuffer<double>::alignment, 0u) << n;
    EXPECT_EQ(b.size(), n);
  }
}

TEST(AlignedBuffer, LargeArraysStartOnAHugePageAndHoldTheirValues) {
  const std::size_t n = (std::size_t(4) << 20) / sizeof(float) + 3; // just over the threshold
  AlignedBuffer<float> b(n);
  ASSERT_NE(b.data(), nullptr);
  EXPECT_EQ(address(b.data()) % AlignedBuffer<float>::kHugePage, 0u);
  for (std::size_t i = 0; i < n; ++i)
    b[i] = float(i % 1000);
  for (std::size_t i = 0; i < n; i += 4099)
    ASSERT_EQ(b[i], float(i % 1000));
  EXPECT_EQ(b[n - 1], float((n - 1) % 1000));
}

TEST(AlignedBuffer, EmptyHoldsNothing) {
  AlignedBuffer<double> b(0);
  EXPECT_EQ(b.data(), nullptr);
  EXPECT_EQ(b.size(), 0u);
}
