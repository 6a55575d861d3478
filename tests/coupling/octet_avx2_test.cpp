// The tests of octet_test.cpp for the 256-bit form (two AVX2 halves) on any machine: this file is
// compiled with -mno-avx512f (tests/coupling/CMakeLists.txt), so that a machine with AVX-512 tests
// both forms against the one scalar model, and so that both builds' sums are shown equal on one
// machine, not only across machine kinds. On a machine without AVX2 and FMA it skips, as that file
// does.
#define LBMIX_OCTET_SUITE InternalLanes256
#define LBMIX_OCTET_EXPECT_BITS 256
#include "octet_test.cpp"
