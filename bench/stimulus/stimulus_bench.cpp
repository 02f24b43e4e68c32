// Stimulus benchmarks, printed as figures:
//   1. offscreen render (EGL, llvmpipe) of a 100 K-triangle mesh at 1280x1024,
//      Lambert and contours, median of repeated renders of an uploaded mesh
//      (and, as the baseline in the same run, the same frame at 640x512);
//   2. the same for a 650 K-vertex mesh;
//   3. suggestive-contour precomputation (curvature tensors and derivatives)
//      for 650 K vertices;
//   4. presenter frame-interval jitter over 300 frames (needs an X display).
// The malloc tunables of app/main.cpp are set here too (llvmpipe is ~4x
// faster with them).
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <numeric>
#include <vector>

#include "persuade/core/clock.hpp"
#include "persuade/stimulus/curvature_tensor.hpp"
#include "persuade/stimulus/presenter.hpp"
#include "persuade/stimulus/renderer.hpp"
#include "procedural_meshes.hpp"

namespace {

using namespace persuade;
using namespace persuade::stimulus;
using WallClock = std::chrono::steady_clock;

double ms_since(WallClock::time_point start) {
  return std::chrono::duration<double, std::milli>(WallClock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double median_render_ms(Renderer& renderer, int handle, RenderStyle style, int width, int height,
                        int reps, int msaa = 4) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=2,1.6,3.2;target=0,0,0;up=0,1,0;fov=35");
  options.camera.width = width;
  options.camera.height = height;
  options.style = style;
  options.msaa_samples = msaa;
  renderer.render(handle, options);  // warm-up (buffers, contour data)
  std::vector<double> times;
  for (int i = 0; i < reps; ++i) {
    const auto start = WallClock::now();
    renderer.render(handle, options);
    times.push_back(ms_since(start));
  }
  return median(times);
}

void render_figures(Renderer& renderer, const filter::Mesh& mesh, const char* name) {
  const int handle = renderer.upload(mesh);
  const double full = median_render_ms(renderer, handle, RenderStyle::lambert, 1280, 1024, 9);
  const double quarter = median_render_ms(renderer, handle, RenderStyle::lambert, 640, 512, 9);
  const double no_msaa = median_render_ms(renderer, handle, RenderStyle::lambert, 1280, 1024, 9, 1);
  const double contours = median_render_ms(renderer, handle, RenderStyle::contours, 1280, 1024, 5);
  std::printf("%s (%lld vertices, %lld triangles):\n", name,
              static_cast<long long>(mesh.vertex_count()),
              static_cast<long long>(mesh.face_count()));
  std::printf(
      "  lambert 1280x1024, 4x MSAA + mask pass + readback: %.1f ms (640x512 baseline %.1f ms, "
      "ratio %.2f)\n",
      full, quarter, full / quarter);
  std::printf("  lambert 1280x1024 without MSAA: %.1f ms\n", no_msaa);
  std::printf("  contours 1280x1024 (per-view kappa_r on the CPU + draw): %.1f ms\n", contours);
}

void presenter_jitter() {
  const char* display = std::getenv("DISPLAY");
  if (display == nullptr || *display == '\0') {
    std::printf("presenter jitter: skipped (no DISPLAY; run under xvfb-run)\n");
    return;
  }
  SteadyClock clock;
  PresenterConfig config;
  config.fullscreen = true;
  config.photodiode = true;
  Presenter presenter(config, clock, nullptr);
  presenter.show_fixation();
  for (int i = 0; i < 301; ++i) presenter.step();
  std::vector<double> intervals;
  for (const auto& f : presenter.frames()) {
    if (f.frame > 0) intervals.push_back(double(f.interval_us) / 1000.0);
  }
  const double mean =
      std::accumulate(intervals.begin(), intervals.end(), 0.0) / double(intervals.size());
  double ss = 0, worst = 0;
  for (double x : intervals) {
    ss += (x - mean) * (x - mean);
    worst = std::max(worst, x);
  }
  const auto timing = presenter.timing();
  std::printf(
      "presenter 1280x1024, %zu intervals (%s): mean %.3f ms, SD %.3f ms, max %.3f ms, dropped "
      "%d\n",
      intervals.size(), timing.reason.c_str(), mean, std::sqrt(ss / double(intervals.size() - 1)),
      worst, presenter.total_dropped_frames());
}

}  // namespace

int main() {
  const auto cpu_start = std::clock();
  const auto wall_start = WallClock::now();
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  Renderer renderer(GlBackend::egl);
  std::printf("renderer: %s\n", renderer.gl_renderer().c_str());
  // 280 x 180 grid = 50 400 vertices, 100 800 triangles.
  render_figures(renderer, persuade::testing::make_torus(1.0, 0.35, 280, 180),
                 "torus 100K triangles");
  // 1000 x 650 grid = 650 000 vertices, 1.3 M triangles.
  const auto big = persuade::testing::make_torus(1.0, 0.35, 1000, 650);
  render_figures(renderer, big, "torus 650K vertices");
  const auto start = WallClock::now();
  const auto tensors = compute_curvature_tensors(big);
  std::printf(
      "suggestive-contour precomputation (curvature tensors + derivatives), %zu vertices: %.2f s\n",
      tensors.size(), ms_since(start) / 1000.0);
  presenter_jitter();
  // On a shared machine the wall time per render grows with the load; the
  // CPU/wall ratio tells how much of the two cores this process got.
  std::printf("process CPU time / wall time: %.2f\n",
              double(std::clock() - cpu_start) / CLOCKS_PER_SEC / (ms_since(wall_start) / 1000.0));
  return 0;
}
