#pragma once
// exp for float kernels that the compiler can vectorise: Cephes' expf
// polynomial with the 2^n scale built from the exponent bits; no branches,
// no calls. Relative error < 2e-7 for x in [−87, 0] (inputs below clamp).
#include <bit>
#include <cstdint>

namespace persuade::filter::detail {

inline float fast_exp_nonpositive(float x) {
  x = x < -87.0f ? -87.0f : x;
  const float n = static_cast<float>(static_cast<std::int32_t>(x * 1.44269504f - 0.5f));
  const float r = x - n * 0.693359375f + n * 2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * r + 1.3981999507e-3f;
  p = p * r + 8.3334519073e-3f;
  p = p * r + 4.1665795894e-2f;
  p = p * r + 1.6666665459e-1f;
  p = p * r + 5.0000001201e-1f;
  const float y = p * r * r + r + 1.0f;
  const std::int32_t bits = (static_cast<std::int32_t>(n) + 127) << 23;
  return y * std::bit_cast<float>(bits);
}

}  // namespace persuade::filter::detail
