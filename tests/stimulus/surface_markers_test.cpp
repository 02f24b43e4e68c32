// The Pupil surface markers as they reach the screen: a window presenter on
// X (Xvfb in CI) draws them, the test grabs the window's pixels from the X
// server and finds the four markers with OpenCV's own AprilTag detector
// (DICT_APRILTAG_36h11, the dictionary Pupil Capture's surface tracker
// uses), each at its corner, the stimulus untouched between them.
#include <gtest/gtest.h>

#include <X11/Xlib.h>
#include <X11/Xutil.h>

#include <algorithm>
#include <utility>

#include <opencv2/aruco.hpp>
#include <opencv2/core.hpp>

#include "persuade/core/clock.hpp"
#include "persuade/core/error.hpp"
#include "persuade/stimulus/presenter.hpp"
#include "persuade/stimulus/surface_markers.hpp"
#include "presenter_test_support.hpp"
#include "x_display.hpp"

namespace persuade::stimulus {
namespace {

/// The top-left w x h pixels of the X screen, grey.
cv::Mat grab_screen(int w, int h) {
  Display* display = XOpenDisplay(nullptr);
  if (display == nullptr) return {};
  XImage* image =
      XGetImage(display, DefaultRootWindow(display), 0, 0, static_cast<unsigned>(w),
                static_cast<unsigned>(h), AllPlanes, ZPixmap);
  cv::Mat grey(h, w, CV_8UC1);
  for (int y = 0; y < h && image != nullptr; ++y) {
    for (int x = 0; x < w; ++x) {
      const unsigned long p = XGetPixel(image, x, y);
      const auto channel = [&](unsigned long mask) {
        int shift = 0;
        while (mask != 0 && ((mask >> shift) & 1ul) == 0) ++shift;
        return static_cast<int>((p & mask) >> shift);
      };
      grey.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(
          (channel(image->red_mask) + channel(image->green_mask) + channel(image->blue_mask)) / 3);
    }
  }
  if (image != nullptr) XDestroyImage(image);
  XCloseDisplay(display);
  return grey;
}

PresenterConfig marker_config() {
  PresenterConfig config = persuade::testing::small_presenter_config();
  config.virtual_photodiode = false;  // it would cover a marker
  config.surface_markers = true;
  return config;
}

/// What a window presenter with the markers on shows of `image`, grabbed
/// from the X server, and the AprilTag markers OpenCV finds on it.
struct MarkerScreen {
  cv::Mat screen;
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
};

MarkerScreen show_with_markers(const PresenterConfig& config, const Image& image) {
  SteadyClock clock;
  auto presenter = open_presenter(PresenterBackend::window, config, clock, nullptr);
  presenter->show_image(image);
  for (int i = 0; i < 5; ++i) presenter->step();
  MarkerScreen out;
  out.screen = grab_screen(config.width_px, config.height_px);
  if (out.screen.empty()) return out;
  const auto dictionary = cv::aruco::getPredefinedDictionary(cv::aruco::DICT_APRILTAG_36h11);
  cv::aruco::detectMarkers(out.screen, dictionary, out.corners, out.ids);
  return out;
}

TEST(SurfaceMarkers, TheFourCornerMarkersAreFoundOnScreenByAnAprilTagDetector) {
  ASSERT_TRUE(persuade::testing::ensure_x_display()) << "no X display and Xvfb could not be started";
  const PresenterConfig config = marker_config();
  const auto [screen, corners, ids] =
      show_with_markers(config, persuade::testing::gradient_image(320, 256));
  ASSERT_FALSE(screen.empty());
  ASSERT_EQ(ids.size(), 4u);
  const auto layout = surface_marker_layout(config.width_px, config.height_px,
                                            config.surface_marker_cell_px);
  for (const SurfaceMarkerPlacement& m : layout) {
    const auto it = std::find(ids.begin(), ids.end(), m.id);
    ASSERT_NE(it, ids.end()) << "marker " << m.id;
    const auto& c = corners[static_cast<std::size_t>(it - ids.begin())];
    float min_x = 1e9f, min_y = 1e9f, max_x = -1e9f, max_y = -1e9f;
    for (const auto& p : c) {
      min_x = std::min(min_x, p.x);
      max_x = std::max(max_x, p.x);
      min_y = std::min(min_y, p.y);
      max_y = std::max(max_y, p.y);
    }
    EXPECT_NEAR(min_x, m.x_px, 2.0) << "marker " << m.id;
    EXPECT_NEAR(min_y, m.y_top_px, 2.0) << "marker " << m.id;
    EXPECT_NEAR(max_x - min_x, m.side_px, 3.0) << "marker " << m.id;
    EXPECT_NEAR(max_y - min_y, m.side_px, 3.0) << "marker " << m.id;
  }
  // Ids 0-3 run clockwise from the top-left corner.
  EXPECT_LT(layout[0].x_px, layout[1].x_px);
  EXPECT_LT(layout[1].y_top_px, layout[2].y_top_px);
  EXPECT_GT(layout[2].x_px, layout[3].x_px);
  // The stimulus, centred, is what the presenter uploaded: its top-left pixel.
  const int x0 = (config.width_px - 320) / 2, y0 = (config.height_px - 256) / 2;
  EXPECT_NEAR(screen.at<std::uint8_t>(y0, x0), (0 + 40 + 80) / 3, 2);
}

// A stimulus the size of the screen is drawn scaled down into
// stimulus_rect, clear of the four corner squares: the markers are all
// found, each corner square shows the marker's white zone, and the image's
// own grey fills the rectangle up to its edges.
TEST(SurfaceMarkers, AFullScreenStimulusIsScaledToLeaveTheMarkersFree) {
  ASSERT_TRUE(persuade::testing::ensure_x_display()) << "no X display and Xvfb could not be started";
  const PresenterConfig config = marker_config();
  Image image(config.width_px, config.height_px, 1);
  std::fill(image.pixels.begin(), image.pixels.end(), std::uint8_t{40});
  const MarkerScreen shown = show_with_markers(config, image);
  const cv::Mat& screen = shown.screen;
  ASSERT_FALSE(screen.empty());
  EXPECT_EQ(shown.ids.size(), 4u);

  const ScreenRect r = stimulus_rect(config, image.width, image.height);
  const int x0 = static_cast<int>(r.x_px), y0 = static_cast<int>(r.y_px);
  const int x1 = x0 + static_cast<int>(r.width_px) - 1, y1 = y0 + static_cast<int>(r.height_px) - 1;
  ASSERT_LT(r.width_px, config.width_px);
  // The image's grey at the rectangle's four corners, the marker's white
  // quiet zone at each screen corner.
  for (const auto& [x, y] : {std::pair{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}})
    EXPECT_NEAR(screen.at<std::uint8_t>(y, x), 40, 2) << x << "," << y;
  const int w = config.width_px - 1, h = config.height_px - 1;
  for (const auto& [x, y] : {std::pair{0, 0}, {w, 0}, {w, h}, {0, h}})
    EXPECT_EQ(screen.at<std::uint8_t>(y, x), 255) << x << "," << y;
}

// stimulus_rect: centred at its own size unless a marker would be covered,
// then the smallest uniform shrink that clears the corner squares.
TEST(SurfaceMarkers, StimulusRectShrinksOnlyWhatWouldCoverAMarker) {
  PresenterConfig config;
  config.width_px = 1280;
  config.height_px = 1024;
  const auto same = [](const ScreenRect& a, const ScreenRect& b) {
    return a.x_px == b.x_px && a.y_px == b.y_px && a.width_px == b.width_px &&
           a.height_px == b.height_px;
  };
  // No markers: centred, even when it fills the screen (or is larger).
  EXPECT_TRUE(same(stimulus_rect(config, 1280, 1024), {0, 0, 1280, 1024}));
  EXPECT_TRUE(same(stimulus_rect(config, 641, 400), {319.5, 312, 641, 400}));
  config.surface_markers = true;  // corner squares of 100 px
  // The paper's full-screen stimulus: 1080 x 864 at (100, 80).
  EXPECT_TRUE(same(stimulus_rect(config, 1280, 1024), {100, 80, 1080, 864}));
  // A wide panorama is limited by its height: 824 px high.
  const ScreenRect wide = stimulus_rect(config, 1280, 900);
  EXPECT_EQ(wide.height_px, 824);
  EXPECT_EQ(wide.width_px, 1172);  // 1280 x 824 / 900, rounded
  EXPECT_EQ(wide.y_px, 100);
  // Narrow or low enough to pass between the corners: untouched.
  EXPECT_TRUE(same(stimulus_rect(config, 1080, 1024), {100, 0, 1080, 1024}));
  EXPECT_TRUE(same(stimulus_rect(config, 1280, 824), {0, 100, 1280, 824}));
  EXPECT_TRUE(same(stimulus_rect(config, 320, 256), {480, 384, 320, 256}));
  // The drawn rectangle never reaches into a corner square.
  for (const auto& [w, h] : {std::pair{1280, 1024}, {1600, 1200}, {1280, 900}, {2000, 500}}) {
    const ScreenRect r = stimulus_rect(config, w, h);
    const bool clear_x = r.x_px >= 100 && r.x_px + r.width_px <= 1180;
    const bool clear_y = r.y_px >= 100 && r.y_px + r.height_px <= 924;
    EXPECT_TRUE(clear_x || clear_y) << w << "x" << h;
  }
}

TEST(SurfaceMarkers, AnIdOutsideTheDictionaryIsRefused) {
  EXPECT_EQ(surface_marker_cells(0)[0], 0) << "the border is black";
  EXPECT_THROW(surface_marker_cells(-1), InputError);
  EXPECT_THROW(surface_marker_cells(100000), InputError);
}

}  // namespace
}  // namespace persuade::stimulus
