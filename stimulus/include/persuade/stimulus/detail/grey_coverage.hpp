#pragma once
// The colour pass's readback (grey, coverage) turned into the RGB image and
// the coverage mask, exposed for its tests.
#include <cstdint>

#include "persuade/stimulus/image.hpp"

namespace persuade::stimulus::detail {

/// The part of the image that was read back: `width` x `height` pixels from
/// (x0, y0) in GL window coordinates (y up), rows bottom first as
/// glReadPixels writes them, two bytes a pixel: grey, then coverage (the
/// resolved fraction of covered samples, 0-255).
struct GreyCoverageBlock {
  const std::uint8_t* data = nullptr;
  int x0 = 0, y0 = 0, width = 0, height = 0;
};

/// Fills `color` (RGB, grey in every channel) and `coverage` (255 where the
/// coverage is >= 1/2, else 0), both top row first and already sized. Pixels
/// outside the block get `background` and coverage 0. Returns the number of
/// covered pixels. Uses SSSE3 when the CPU has it.
std::int64_t split_grey_coverage(const GreyCoverageBlock& block, std::uint8_t background,
                                 Image& color, Image& coverage);
/// The same without vector instructions (the fallback, and its reference).
std::int64_t split_grey_coverage_scalar(const GreyCoverageBlock& block, std::uint8_t background,
                                        Image& color, Image& coverage);

}  // namespace persuade::stimulus::detail
