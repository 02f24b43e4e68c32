#include "persuade/stimulus/image.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <string>
#include <string_view>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"

namespace persuade::stimulus {

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.channels != 1 && image.channels != 3) throw RunError("write_png: 1 or 3 channels");
  const int type = image.channels == 1 ? CV_8UC1 : CV_8UC3;
  cv::Mat view(image.height, image.width, type, const_cast<std::uint8_t*>(image.pixels.data()));
  cv::Mat bgr;
  if (image.channels == 3) {
    cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  } else {
    bgr = view;
  }
  std::vector<unsigned char> bytes;
  if (!cv::imencode(".png", bgr, bytes, {cv::IMWRITE_PNG_COMPRESSION, 6})) {
    throw RunError(path.string() + ": cannot encode PNG");
  }
  write_file_atomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

Image read_png(const std::filesystem::path& path, int channels) {
  const cv::Mat loaded =
      cv::imread(path.string(), channels == 1 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (loaded.empty()) throw InputError(SourceLocation{path.string(), {}, {}}, "cannot read image");
  cv::Mat converted;
  if (channels == 3) {
    cv::cvtColor(loaded, converted, cv::COLOR_BGR2RGB);
  } else {
    converted = loaded;
  }
  Image image(converted.cols, converted.rows, channels);
  for (int y = 0; y < converted.rows; ++y) {
    const auto* row = converted.ptr<std::uint8_t>(y);
    std::copy(row, row + std::size_t(converted.cols) * channels,
              image.pixels.begin() + std::ptrdiff_t(y) * converted.cols * channels);
  }
  return image;
}

}  // namespace persuade::stimulus
