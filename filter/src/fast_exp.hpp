#pragma once
// exp for float kernels that the compiler can vectorise: Cephes' expf
// polynomial with the 2^n scale built from the exponent bits; no branches,
// no calls. Relative error < 2e-7 for x in [−87, 0] (inputs below clamp).
// The AVX2 form below performs the same operations in the same order, so
// both give the same bits.
#include <bit>
#include <cstdint>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace persuade::filter::detail {

namespace exp_constants {
constexpr float kLowest = -87.0f;
constexpr float kLog2e = 1.44269504f;
constexpr float kLn2High = 0.693359375f, kLn2Low = 2.12194440e-4f;
// Polynomial coefficients, highest degree first.
constexpr float kPoly[6] = {1.9875691500e-4f, 1.3981999507e-3f, 8.3334519073e-3f,
                            4.1665795894e-2f, 1.6666665459e-1f, 5.0000001201e-1f};
}  // namespace exp_constants

inline float fast_exp_nonpositive(float x) {
  using namespace exp_constants;
  x = x < kLowest ? kLowest : x;
  const float n = static_cast<float>(static_cast<std::int32_t>(x * kLog2e - 0.5f));
  const float r = x - n * kLn2High + n * kLn2Low;
  float p = kPoly[0];
  for (int i = 1; i < 6; ++i) p = p * r + kPoly[i];
  const float y = p * r * r + r + 1.0f;
  const std::int32_t bits = (static_cast<std::int32_t>(n) + 127) << 23;
  return y * std::bit_cast<float>(bits);
}

#if defined(__x86_64__)
__attribute__((target("avx2"))) inline __m256 fast_exp_nonpositive_avx2(__m256 x) {
  using namespace exp_constants;
  x = _mm256_max_ps(x, _mm256_set1_ps(kLowest));
  const __m256i ni = _mm256_cvttps_epi32(
      _mm256_sub_ps(_mm256_mul_ps(x, _mm256_set1_ps(kLog2e)), _mm256_set1_ps(0.5f)));
  const __m256 n = _mm256_cvtepi32_ps(ni);
  const __m256 r = _mm256_add_ps(_mm256_sub_ps(x, _mm256_mul_ps(n, _mm256_set1_ps(kLn2High))),
                                 _mm256_mul_ps(n, _mm256_set1_ps(kLn2Low)));
  __m256 p = _mm256_set1_ps(kPoly[0]);
  for (int i = 1; i < 6; ++i) p = _mm256_add_ps(_mm256_mul_ps(p, r), _mm256_set1_ps(kPoly[i]));
  const __m256 y =
      _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(_mm256_mul_ps(p, r), r), r), _mm256_set1_ps(1.0f));
  const __m256i scale = _mm256_slli_epi32(_mm256_add_epi32(ni, _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(y, _mm256_castsi256_ps(scale));
}
#endif

}  // namespace persuade::filter::detail
