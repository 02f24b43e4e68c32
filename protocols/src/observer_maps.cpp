// Attention maps of a stimulus: image saliency (OpenCV contrib) of the
// rendered pixels and the rendered mesh saliency of the visible surface.
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/saliency.hpp>

#if defined(__SANITIZE_ADDRESS__)
#define PERSUADE_HAS_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define PERSUADE_HAS_LSAN 1
#endif
#endif
#if PERSUADE_HAS_LSAN
#include <sanitizer/lsan_interface.h>
#endif

#include "persuade/core/error.hpp"
#include "observer_maps.hpp"
#include "persuade/protocols/observer.hpp"

namespace persuade::protocols {
namespace fs = std::filesystem;

namespace {

// Allocations made while one of these lives are left out of
// LeakSanitizer's report (a no-op in builds without it).
#if PERSUADE_HAS_LSAN
using IgnoreLeaksInScope = __lsan::ScopedDisabler;
#else
struct IgnoreLeaksInScope {};
#endif

// Scales a float map so that its maximum is 1 (all-zero maps stay zero).
void normalise_to_max(cv::Mat& map) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(map, &lo, &hi);
  if (hi > 0) map /= hi;
}

std::vector<float> to_vector(const cv::Mat& map) {
  cv::Mat contiguous = map.isContinuous() ? map : map.clone();
  return {contiguous.ptr<float>(0), contiguous.ptr<float>(0) + contiguous.total()};
}

// Blurs at full resolution (the spread of attention, in stimulus pixels),
// then averages into grid cells.
cv::Mat to_grid(const cv::Mat& full, cv::Size grid, double blur_sd_px) {
  cv::Mat blurred;
  // Blurring a quarter-resolution copy is equivalent for these smooth maps
  // and 16 times cheaper.
  cv::Mat small;
  cv::resize(full, small, cv::Size(std::max(1, full.cols / 4), std::max(1, full.rows / 4)), 0, 0,
             cv::INTER_AREA);
  cv::GaussianBlur(small, blurred, cv::Size(0, 0), std::max(0.5, blur_sd_px / 4));
  cv::Mat out;
  cv::resize(blurred, out, grid, 0, 0, cv::INTER_AREA);
  normalise_to_max(out);
  return out;
}

// Blurs a map already at a quarter of the stimulus resolution by the
// spread of attention (given in stimulus pixels), then averages into cells.
cv::Mat quarter_to_grid(const cv::Mat& quarter, cv::Size grid, double blur_sd_px) {
  cv::Mat blurred;
  cv::GaussianBlur(quarter, blurred, cv::Size(0, 0), std::max(0.5, blur_sd_px / 4));
  cv::Mat out;
  cv::resize(blurred, out, grid, 0, 0, cv::INTER_AREA);
  normalise_to_max(out);
  return out;
}

// Spectral residual (Hou & Zhang 2007) of one 8-bit channel, computed by
// OpenCV on a side x side copy and returned at the input size, max 1.
cv::Mat spectral_residual(const cv::Mat& channel, int side) {
  cv::Mat out;
  auto sr = cv::saliency::StaticSaliencySpectralResidual::create();
  sr->setImageWidth(side);
  sr->setImageHeight(side);
  if (!sr->computeSaliency(channel, out)) throw RunError("spectral-residual saliency failed");
  out.convertTo(out, CV_32F);
  cv::patchNaNs(out, 0.0);
  normalise_to_max(out);
  return out;
}

// Fine-grained static saliency (Montabone & Soto 2010) on a 320-pixel-wide
// copy of the full image (centre-surround differences at several scales),
// returned at `size`.
cv::Mat fine_grained(const cv::Mat& grey, cv::Size size) {
  const double scale = std::min(1.0, 320.0 / grey.cols);
  cv::Mat small;
  cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat fine;
  auto fg = cv::saliency::StaticSaliencyFineGrained::create();
  if (!fg->computeSaliency(small, fine)) throw RunError("fine-grained saliency failed");
  fine.convertTo(fine, CV_32F);
  cv::resize(fine, fine, size, 0, 0, cv::INTER_AREA);
  normalise_to_max(fine);
  return fine;
}

// Colour: the spectral residual of CIE Lab's two opponent channels (a:
// red-green, b: blue-yellow), summed. A grey picture has none (its opponent
// channels are flat; their spectral residual would be noise).
cv::Mat colour_saliency(const cv::Mat& bgr) {
  cv::Mat lab;
  {
    // OpenCV 4.6 builds its BGR->Lab lookup tables (4.7 MB) on first use
    // and never frees them; the sanitizer build's leak check is told to
    // ignore what this one call allocates (the float path builds the same
    // tables).
    [[maybe_unused]] const IgnoreLeaksInScope third_party_tables;
    cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);
  }
  std::vector<cv::Mat> planes;
  cv::split(lab, planes);
  cv::Mat sum = cv::Mat::zeros(bgr.size(), CV_32F);
  for (int c = 1; c <= 2; ++c) {
    cv::Scalar mean, sd;
    cv::meanStdDev(planes[static_cast<std::size_t>(c)], mean, sd);
    if (sd[0] < 2.0) continue;  // no colour contrast to speak of
    sum += spectral_residual(planes[static_cast<std::size_t>(c)], 64);
  }
  normalise_to_max(sum);
  return sum;
}

}  // namespace

fs::path mesh_saliency_path(const fs::path& stimulus_png) {
  fs::path p = stimulus_png;
  p.replace_extension(".saliency.png");
  return p;
}

AttentionMaps attention_maps_of_pixels(const cv::Mat& bgr, double cell_px, double blur_sd_px) {
  if (!(cell_px >= 1)) throw InputError("attention maps: cell size must be at least 1 px");
  cv::Mat grey;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = bgr;
  }
  AttentionMaps maps;
  maps.image_width = grey.cols;
  maps.image_height = grey.rows;
  maps.cell_px = cell_px;
  maps.grid_width = std::max(1, static_cast<int>(std::ceil(grey.cols / cell_px)));
  maps.grid_height = std::max(1, static_cast<int>(std::ceil(grey.rows / cell_px)));
  const cv::Size grid(maps.grid_width, maps.grid_height);
  // The channels are computed on a quarter-resolution copy: every one of
  // them ends blurred by about 1 degree and averaged into 16-px cells, and
  // the spectral residual works on 64 or 128 px anyway.
  const cv::Size quarter(std::max(1, (grey.cols + 3) / 4), std::max(1, (grey.rows + 3) / 4));
  cv::Mat small_grey, small_bgr;
  cv::resize(grey, small_grey, quarter, 0, 0, cv::INTER_AREA);
  maps.spectral = to_vector(quarter_to_grid(spectral_residual(small_grey, 64), grid, blur_sd_px));
  maps.spectral_fine =
      to_vector(quarter_to_grid(spectral_residual(small_grey, 128), grid, blur_sd_px));
  maps.fine_grained = to_vector(quarter_to_grid(fine_grained(grey, quarter), grid, blur_sd_px));
  if (bgr.channels() == 3) {
    cv::resize(bgr, small_bgr, quarter, 0, 0, cv::INTER_AREA);
    maps.colour = to_vector(quarter_to_grid(colour_saliency(small_bgr), grid, blur_sd_px));
  } else {
    maps.colour.assign(maps.spectral.size(), 0.0f);
  }
  return maps;
}

cv::Mat as_drawn(const cv::Mat& pixels, cv::Size size) {
  if (size == pixels.size()) return pixels;
  cv::Mat out;
  const bool shrinking = size.width < pixels.cols;
  cv::resize(pixels, out, size, 0, 0, shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

AttentionMaps compute_attention_maps(const fs::path& stimulus_png, double cell_px,
                                     double blur_sd_px, int drawn_width_px, int drawn_height_px) {
  if (!(cell_px >= 1)) throw InputError("attention maps: cell size must be at least 1 px");
  const cv::Mat file_pixels = cv::imread(stimulus_png.string(), cv::IMREAD_COLOR);
  if (file_pixels.empty())
    throw InputError(SourceLocation{stimulus_png.string(), {}, {}}, "cannot read image");
  const cv::Size drawn = drawn_width_px > 0 && drawn_height_px > 0
                             ? cv::Size(drawn_width_px, drawn_height_px)
                             : file_pixels.size();
  const cv::Mat bgr = as_drawn(file_pixels, drawn);
  AttentionMaps maps = attention_maps_of_pixels(bgr, cell_px, blur_sd_px);
  const cv::Size grid(maps.grid_width, maps.grid_height);

  const fs::path mesh_file = mesh_saliency_path(stimulus_png);
  std::error_code ec;
  if (fs::exists(mesh_file, ec)) {
    cv::Mat mesh = cv::imread(mesh_file.string(), cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
    if (mesh.empty())
      throw InputError(SourceLocation{mesh_file.string(), {}, {}}, "cannot read image");
    if (mesh.size() != file_pixels.size()) {
      throw InputError(SourceLocation{mesh_file.string(), {}, {}},
                       "mesh-saliency image is " + std::to_string(mesh.cols) + "x" +
                           std::to_string(mesh.rows) + ", the stimulus " +
                           std::to_string(file_pixels.cols) + "x" +
                           std::to_string(file_pixels.rows));
    }
    mesh.convertTo(mesh, CV_32F);
    mesh = as_drawn(mesh, drawn);
    maps.mesh_saliency = to_vector(to_grid(mesh, grid, blur_sd_px));
  }
  return maps;
}

std::shared_ptr<const AttentionMaps> AttentionMapCache::get(const fs::path& stimulus_png,
                                                         int drawn_width_px, int drawn_height_px) {
  std::error_code ec;
  const auto size = fs::file_size(stimulus_png, ec);
  const auto stamp = fs::last_write_time(stimulus_png, ec).time_since_epoch().count();
  const auto mesh_stamp =
      fs::last_write_time(mesh_saliency_path(stimulus_png), ec).time_since_epoch().count();
  const std::string key = stimulus_png.string() + "|" + std::to_string(size) + "|" +
                          std::to_string(stamp) + "|" + std::to_string(mesh_stamp) + "|" +
                          std::to_string(drawn_width_px) + "x" + std::to_string(drawn_height_px);
  {
    std::lock_guard lock(mutex_);
    for (const auto& [k, maps] : entries_) {
      if (k == key) return maps;
    }
  }
  auto maps = std::make_shared<const AttentionMaps>(
      compute_attention_maps(stimulus_png, 16, 40, drawn_width_px, drawn_height_px));
  std::lock_guard lock(mutex_);
  entries_.emplace_back(key, maps);
  return maps;
}

}  // namespace persuade::protocols
