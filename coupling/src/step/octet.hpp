#pragma once
// The eight lanes of doubles of the internal-fluid momentum's sums (stages.cpp,
// measure_internal_momentum), private to the coupling library; a header of its own so that a unit
// test holds both vector forms to one scalar model of their lanes (tests/coupling/octet_test.cpp).
// LBMIX_INTERNAL_LANES: 1 where a vector form exists (AVX-512, or AVX2 with FMA), else 0 (the
// cells summed one by one).
#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))
#include <immintrin.h>
#define LBMIX_INTERNAL_LANES 1

namespace lbmix::coupling::detail {
// Each form in an inline namespace of its own, so that a translation unit built for the other form
// (the test of the 256-bit form on an AVX-512 machine, tests/coupling/octet_avx2_test.cpp) defines
// other symbols, not a second definition of these.
#if defined(__AVX512F__)
inline namespace lanes512 {
inline constexpr int oct_vector_bits = 512;
#else
inline namespace lanes256 {
inline constexpr int oct_vector_bits = 256;
#endif

// Eight lanes of doubles for the internal-fluid momentum's sums (measure_internal_momentum): one
// 512-bit vector with AVX-512, two 256-bit halves (lanes 0-3, 4-7) with AVX2 and FMA, each lane
// with the same operations in the same order, so that both builds sum to the same bits. Masked
// lanes (k: a run's cells) load 0 and give phi 0, as AVX-512's zero-masked forms do.
// The sum of 4 lanes: the halves, then the pair.
inline double quarter_sum(__m256d s4) {
  const __m128d s2 = _mm_add_pd(_mm256_castpd256_pd128(s4), _mm256_extractf128_pd(s4, 1));
  return _mm_cvtsd_f64(_mm_add_sd(s2, _mm_unpackhi_pd(s2, s2)));
}
#if defined(__AVX512F__)
struct Oct {
  __m512d v;
  static Oct zero() { return {_mm512_setzero_pd()}; }
  static Oct all(double x) { return {_mm512_set1_pd(x)}; }
  static Oct index() { return {_mm512_set_pd(7.0, 6.0, 5.0, 4.0, 3.0, 2.0, 1.0, 0.0)}; }
  static Oct load(unsigned k, const double* p) { return {_mm512_maskz_loadu_pd(__mmask8(k), p)}; }
  friend Oct operator+(Oct a, Oct b) { return {_mm512_add_pd(a.v, b.v)}; }
  friend Oct operator*(Oct a, Oct b) { return {_mm512_mul_pd(a.v, b.v)}; }
  static Oct fmadd(Oct a, Oct b, Oct c) { return {_mm512_fmadd_pd(a.v, b.v, c.v)}; }
  static Oct fmsub(Oct a, Oct b, Oct c) { return {_mm512_fmsub_pd(a.v, b.v, c.v)}; }
  // min(max(reach - sqrt(r2), 0), 1) in the lanes of k, 0 elsewhere
  static Oct phi(unsigned k, Oct reach, Oct r2) {
    const __mmask8 m = __mmask8(k);
    const __m512d r = _mm512_maskz_sqrt_pd(m, r2.v);
    return {_mm512_maskz_min_pd(m, _mm512_maskz_max_pd(m, _mm512_sub_pd(reach.v, r), _mm512_setzero_pd()),
                                _mm512_set1_pd(1.0))};
  }
  // The sum of the 8 lanes: halves (lane j + lane j + 4), then quarters, then the pair. The masked
  // forms of the intrinsics with all lanes set: GCC 12's unmasked ones warn of an uninitialised
  // value inside their own header (GCC bug 105593).
  double sum() const {
    return quarter_sum(
        _mm256_add_pd(_mm512_maskz_extractf64x4_pd(0xF, v, 0), _mm512_maskz_extractf64x4_pd(0xF, v, 1)));
  }
};
#else
struct Oct {
  __m256d lo, hi;
  static Oct zero() { return {_mm256_setzero_pd(), _mm256_setzero_pd()}; }
  static Oct all(double x) { return {_mm256_set1_pd(x), _mm256_set1_pd(x)}; }
  static Oct index() { return {_mm256_set_pd(3.0, 2.0, 1.0, 0.0), _mm256_set_pd(7.0, 6.0, 5.0, 4.0)}; }
  // lane j of the mask: all bits where bit j of k is set
  static __m256i lanes(unsigned k, int first) {
    const __m256i bit = _mm256_set_epi64x(8ll << first, 4ll << first, 2ll << first, 1ll << first);
    return _mm256_cmpeq_epi64(_mm256_and_si256(_mm256_set1_epi64x(k), bit), bit);
  }
  static Oct load(unsigned k, const double* p) {
    return {_mm256_maskload_pd(p, lanes(k, 0)), _mm256_maskload_pd(p + 4, lanes(k, 4))};
  }
  friend Oct operator+(Oct a, Oct b) { return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)}; }
  friend Oct operator*(Oct a, Oct b) { return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)}; }
  static Oct fmadd(Oct a, Oct b, Oct c) {
    return {_mm256_fmadd_pd(a.lo, b.lo, c.lo), _mm256_fmadd_pd(a.hi, b.hi, c.hi)};
  }
  static Oct fmsub(Oct a, Oct b, Oct c) {
    return {_mm256_fmsub_pd(a.lo, b.lo, c.lo), _mm256_fmsub_pd(a.hi, b.hi, c.hi)};
  }
  static Oct phi(unsigned k, Oct reach, Oct r2) {
    auto half = [](__m256i m, __m256d reach, __m256d r2) {
      const __m256d p = _mm256_min_pd(
          _mm256_max_pd(_mm256_sub_pd(reach, _mm256_sqrt_pd(r2)), _mm256_setzero_pd()), _mm256_set1_pd(1.0));
      return _mm256_and_pd(p, _mm256_castsi256_pd(m));
    };
    return {half(lanes(k, 0), reach.lo, r2.lo), half(lanes(k, 4), reach.hi, r2.hi)};
  }
  double sum() const { return quarter_sum(_mm256_add_pd(lo, hi)); }
};
#endif
// The sums of one chunk of 8 cells of a run into P (phi u) and L (phi r x u): the operations of
// measure_internal_momentum, in its order, for Oct and for a test's scalar model of it.
template <class L>
inline void add_internal_chunk(unsigned k, const L& lane_x, const L& ry, const L& rz, const L& ryz2,
                               const L& reach, const L& ux, const L& uy, const L& uz, L& P0, L& P1, L& P2,
                               L& L0, L& L1, L& L2) {
  const L phi = L::phi(k, reach, L::fmadd(lane_x, lane_x, ryz2));
  P0 = L::fmadd(phi, ux, P0);
  P1 = L::fmadd(phi, uy, P1);
  P2 = L::fmadd(phi, uz, P2);
  L0 = L::fmadd(phi, L::fmsub(ry, uz, rz * uy), L0);
  L1 = L::fmadd(phi, L::fmsub(rz, ux, lane_x * uz), L1);
  L2 = L::fmadd(phi, L::fmsub(lane_x, uy, ry * ux), L2);
}

} // namespace lanes512 / lanes256
} // namespace lbmix::coupling::detail
#else
#define LBMIX_INTERNAL_LANES 0
#endif
