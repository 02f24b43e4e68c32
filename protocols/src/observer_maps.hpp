#pragma once
// Internal: the attention maps of pixels already in memory (OpenCV stays out
// of the public headers).
#include <opencv2/core.hpp>

#include "persuade/protocols/observer.hpp"

namespace persuade::protocols {

/// The image-saliency maps of `image` (8-bit, BGR or grey) as drawn 1:1; no
/// mesh saliency.
AttentionMaps attention_maps_of_pixels(const cv::Mat& image, double cell_px = 16,
                                       double blur_sd_px = 40);

/// `pixels` as drawn at `size` (whole pixels): itself at its own size, else
/// resized (area averaging when shrinking, bilinear when enlarging).
cv::Mat as_drawn(const cv::Mat& pixels, cv::Size size);

}  // namespace persuade::protocols
