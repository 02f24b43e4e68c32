// The colour pass's readback split into RGB + coverage: the vector path
// against the scalar one and against a straightforward reference, for blocks
// anywhere in the image and widths that are not multiples of 16.
#include <gtest/gtest.h>

#include <random>

#include "persuade/stimulus/detail/grey_coverage.hpp"

namespace persuade::stimulus::detail {
namespace {

struct Split {
  Image color, coverage;
  std::int64_t covered = 0;
};

// Pixel (x, y), top row first, from a block read bottom row first.
Split reference(const std::vector<std::uint8_t>& data, const GreyCoverageBlock& b, int width,
                int height, std::uint8_t background) {
  Split s{Image(width, height, 3), Image(width, height, 1)};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int gl_y = height - 1 - y;
      std::uint8_t grey = background, mask = 0;
      if (x >= b.x0 && x < b.x0 + b.width && gl_y >= b.y0 && gl_y < b.y0 + b.height) {
        const std::size_t i = (std::size_t(gl_y - b.y0) * std::size_t(b.width) + (x - b.x0)) * 2;
        grey = data[i];
        mask = data[i + 1] >= 128 ? 255 : 0;
      }
      for (int c = 0; c < 3; ++c) s.color.at(x, y, c) = grey;
      s.coverage.at(x, y) = mask;
      s.covered += mask != 0;
    }
  }
  return s;
}

TEST(GreyCoverageSplit, VectorAndScalarPathsMatchTheReferenceForAnyBlock) {
  std::mt19937 random(7);
  const int width = 77, height = 23;
  const struct {
    int x0, y0, w, h;
  } blocks[] = {{0, 0, width, height}, {5, 3, 40, 11}, {0, 7, 16, 16},
                {60, 0, 17, 23},       {31, 22, 1, 1}, {0, 0, 0, 0}};
  for (const auto& box : blocks) {
    std::vector<std::uint8_t> data(std::size_t(box.w) * std::size_t(box.h) * 2);
    for (auto& byte : data) byte = std::uint8_t(random());
    // Coverage right at the threshold too: 127 is not covered, 128 is.
    for (std::size_t i = 1; i < data.size(); i += 8) data[i] = i % 16 == 1 ? 127 : 128;
    const GreyCoverageBlock block{data.data(), box.x0, box.y0, box.w, box.h};
    const Split want = reference(data, block, width, height, 119);
    Split vector{Image(width, height, 3), Image(width, height, 1)};
    Split scalar{Image(width, height, 3), Image(width, height, 1)};
    vector.covered = split_grey_coverage(block, 119, vector.color, vector.coverage);
    scalar.covered = split_grey_coverage_scalar(block, 119, scalar.color, scalar.coverage);
    for (const Split* got : {&vector, &scalar}) {
      EXPECT_EQ(got->color.pixels, want.color.pixels) << box.x0 << "," << box.y0;
      EXPECT_EQ(got->coverage.pixels, want.coverage.pixels) << box.x0 << "," << box.y0;
      EXPECT_EQ(got->covered, want.covered);
    }
  }
}

}  // namespace
}  // namespace persuade::stimulus::detail
