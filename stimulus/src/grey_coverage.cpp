#include "persuade/stimulus/detail/grey_coverage.hpp"

#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace persuade::stimulus::detail {
namespace {

// Converts `count` pixels of one row; returns how many are covered. The
// count is kept in a local: stores through uint8_t pointers may alias it.
using RowSplit = std::int64_t (*)(const std::uint8_t* in, std::uint8_t* rgb, std::uint8_t* mask,
                                  int count);

std::int64_t split_row_scalar(const std::uint8_t* in, std::uint8_t* rgb, std::uint8_t* mask,
                              int count) {
  int covered = 0;
  for (int x = 0; x < count; ++x) {
    const std::uint8_t grey = in[2 * x];
    const int hit = in[2 * x + 1] >> 7;  // coverage >= 128/255
    rgb[3 * x] = grey;
    rgb[3 * x + 1] = grey;
    rgb[3 * x + 2] = grey;
    mask[x] = std::uint8_t(-hit);  // 255 or 0
    covered += hit;
  }
  return covered;
}

#if defined(__x86_64__)
// 16 pixels a step: the grey and coverage bytes are separated with two
// shuffles, the grey bytes tripled into 48 RGB bytes with three more. The
// compiler's version of the scalar loop stores byte by byte.
__attribute__((target("ssse3,popcnt"))) std::int64_t split_row_ssse3(const std::uint8_t* in,
                                                                     std::uint8_t* rgb,
                                                                     std::uint8_t* mask,
                                                                     int count) {
  const __m128i even = _mm_setr_epi8(0, 2, 4, 6, 8, 10, 12, 14, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i odd = _mm_setr_epi8(1, 3, 5, 7, 9, 11, 13, 15, -1, -1, -1, -1, -1, -1, -1, -1);
  const __m128i rgb0 = _mm_setr_epi8(0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4, 5);
  const __m128i rgb1 = _mm_setr_epi8(5, 5, 6, 6, 6, 7, 7, 7, 8, 8, 8, 9, 9, 9, 10, 10);
  const __m128i rgb2 =
      _mm_setr_epi8(10, 11, 11, 11, 12, 12, 12, 13, 13, 13, 14, 14, 14, 15, 15, 15);
  std::int64_t covered = 0;
  int x = 0;
  for (; x + 16 <= count; x += 16) {
    const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 2 * x));
    const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 2 * x + 16));
    const __m128i grey = _mm_unpacklo_epi64(_mm_shuffle_epi8(a, even), _mm_shuffle_epi8(b, even));
    const __m128i cover = _mm_unpacklo_epi64(_mm_shuffle_epi8(a, odd), _mm_shuffle_epi8(b, odd));
    const __m128i hit = _mm_cmplt_epi8(cover, _mm_setzero_si128());  // top bit set: 0xff
    _mm_storeu_si128(reinterpret_cast<__m128i*>(rgb + 3 * x), _mm_shuffle_epi8(grey, rgb0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(rgb + 3 * x + 16), _mm_shuffle_epi8(grey, rgb1));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(rgb + 3 * x + 32), _mm_shuffle_epi8(grey, rgb2));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(mask + x), hit);
    covered += __builtin_popcount(unsigned(_mm_movemask_epi8(hit)));
  }
  return covered + split_row_scalar(in + 2 * x, rgb + 3 * x, mask + x, count - x);
}

bool have_ssse3() {
  static const bool yes = __builtin_cpu_supports("ssse3");
  return yes;
}
#endif

void fill_background(std::uint8_t* rgb, std::uint8_t* mask, int count, std::uint8_t background) {
  std::memset(rgb, background, std::size_t(count) * 3);
  std::memset(mask, 0, std::size_t(count));
}

std::int64_t split(const GreyCoverageBlock& block, std::uint8_t background, Image& color,
                   Image& coverage, RowSplit split_row) {
  const int width = color.width, height = color.height;
  std::int64_t covered = 0;
  for (int y = 0; y < height; ++y) {
    std::uint8_t* rgb = color.pixels.data() + std::size_t(y) * std::size_t(width) * 3;
    std::uint8_t* mask = coverage.pixels.data() + std::size_t(y) * std::size_t(width);
    const int block_row = height - 1 - y - block.y0;  // GL rows run bottom up
    if (block_row < 0 || block_row >= block.height) {
      fill_background(rgb, mask, width, background);
      continue;
    }
    const std::uint8_t* in = block.data + std::size_t(block_row) * std::size_t(block.width) * 2;
    const int x1 = block.x0 + block.width;
    fill_background(rgb, mask, block.x0, background);
    covered += split_row(in, rgb + 3 * block.x0, mask + block.x0, block.width);
    fill_background(rgb + 3 * x1, mask + x1, width - x1, background);
  }
  return covered;
}

}  // namespace

std::int64_t split_grey_coverage_scalar(const GreyCoverageBlock& block, std::uint8_t background,
                                        Image& color, Image& coverage) {
  return split(block, background, color, coverage, split_row_scalar);
}

std::int64_t split_grey_coverage(const GreyCoverageBlock& block, std::uint8_t background,
                                 Image& color, Image& coverage) {
#if defined(__x86_64__)
  if (have_ssse3()) return split(block, background, color, coverage, split_row_ssse3);
#endif
  return split_grey_coverage_scalar(block, background, color, coverage);
}

}  // namespace persuade::stimulus::detail
