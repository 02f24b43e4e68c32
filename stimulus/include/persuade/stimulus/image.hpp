#pragma once
// 8-bit images as the renderer produces them and the PNGs it writes.
// Row-major, top row first (the CameraSpec pixel convention: pixel (i, j) is
// column i, row j, origin top-left), channels interleaved.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace persuade::stimulus {

struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;                  ///< 1 (gray / mask) or 3 (RGB)
  std::vector<std::uint8_t> pixels;  ///< width * height * channels bytes

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(std::size_t(w) * h * c) {}
  bool empty() const { return pixels.empty(); }
  std::uint8_t& at(int x, int y, int channel = 0) {
    return pixels[(std::size_t(y) * width + x) * channels + channel];
  }
  std::uint8_t at(int x, int y, int channel = 0) const {
    return pixels[(std::size_t(y) * width + x) * channels + channel];
  }
};

/// Writes a PNG (8-bit gray or RGB, no gamma chunk) atomically: on failure
/// no file is left at `path`. Throws RunError.
void write_png(const std::filesystem::path& path, const Image& image);
/// Reads a PNG or any image OpenCV reads, as gray (channels=1) or RGB
/// (channels=3). Throws InputError "<path>: cannot read image".
Image read_png(const std::filesystem::path& path, int channels);

}  // namespace persuade::stimulus
