// Suggestive contours (DeCarlo et al. 2003) against analytic surfaces:
// none on a sphere; on a torus, drawn on the analytic kappa_r = 0 locus where
// D_w kappa_r > 0 for the view, within 2 px.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "persuade/filter/mesh_io.hpp"
#include "persuade/stimulus/curvature_tensor.hpp"
#include "persuade/stimulus/image.hpp"
#include "persuade/stimulus/renderer.hpp"
#include "procedural_meshes.hpp"
#include "render_test_support.hpp"
#include "test_support.hpp"

namespace persuade::stimulus {
namespace {

using persuade::testing::make_sphere;
using persuade::testing::make_torus;
using persuade::testing::shared_renderer;

constexpr double kPi = std::numbers::pi;

RenderOptions suggestive_only(const std::string& camera) {
  RenderOptions options;
  options.camera = CameraSpec::parse(camera);
  options.style = RenderStyle::contours;
  options.contours.occluding = false;
  options.background_gray = 1.0;
  options.keep_depth = true;
  return options;
}

std::vector<std::pair<int, int>> ink_pixels(const Image& image, int below) {
  std::vector<std::pair<int, int>> pixels;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      if (image.at(x, y) < below) pixels.emplace_back(x, y);
  return pixels;
}

TEST(CurvatureTensors, SphereHasEqualPrincipalCurvaturesOneOverRadius) {
  const auto sphere = make_sphere(2.0, 4);
  const auto tensors = compute_curvature_tensors(sphere);
  double worst = 0, worst_derivative = 0;
  for (const auto& t : tensors) {
    worst = std::max({worst, std::abs(t.k1 - 0.5), std::abs(t.k2 - 0.5)});
    worst_derivative =
        std::max({worst_derivative, std::abs(t.a), std::abs(t.b), std::abs(t.c), std::abs(t.d)});
  }
  EXPECT_LT(worst, 0.01);             // 2 % of 1/R
  EXPECT_LT(worst_derivative, 0.02);  // constant curvature: C = 0 up to discretisation
}

TEST(CurvatureTensors, TorusCurvaturesMatchAnalyticValues) {
  const double R = 1.0, r = 0.4;
  const int nu = 192, nv = 96;
  const auto torus = make_torus(R, r, nu, nv);
  const auto tensors = compute_curvature_tensors(torus);
  double worst = 0;
  for (int i = 0; i < nu; i += 7) {
    for (int j = 0; j < nv; ++j) {
      const double v = 2 * kPi * j / nv;
      const double k_tube = 1 / r, k_ring = std::cos(v) / (R + r * std::cos(v));
      const auto& t = tensors[std::size_t(i * nv + j)];
      worst = std::max({worst, std::abs(t.k1 - std::max(k_tube, k_ring)),
                        std::abs(t.k2 - std::min(k_tube, k_ring))});
    }
  }
  EXPECT_LT(worst, 0.03);  // of curvatures up to 2.5
}

TEST(SuggestiveContours, SphereHasNone) {
  const auto options = suggestive_only("eye=0.4,0.3,4;target=0,0,0;up=0,1,0;fov=40;size=320x256");
  const RenderResult result = shared_renderer().render(make_sphere(1.0, 5), options);
  EXPECT_TRUE(ink_pixels(result.color, 250).empty());
}

/// Analytic torus (R, r) around z: kappa_r and its derivative along w.
struct AnalyticTorus {
  double R, r;
  Vec3 eye;

  Vec3 point(double u, double v) const {
    return {(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
            r * std::sin(v)};
  }
  struct Local {
    double kappa_r, cos_theta, sin_theta, wu, wv;  // w components on e_u, e_v (unit)
  };
  Local local(double u, double v) const {
    const Vec3 n{std::cos(v) * std::cos(u), std::cos(v) * std::sin(u), std::sin(v)};
    const Vec3 eu{-std::sin(u), std::cos(u), 0};
    const Vec3 ev{-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v)};
    const Vec3 to_eye = normalized(eye - point(u, v));
    Local l{};
    l.cos_theta = dot(n, to_eye);
    const double a = dot(to_eye, eu), b = dot(to_eye, ev);
    l.sin_theta = std::hypot(a, b);
    l.wu = a / l.sin_theta;
    l.wv = b / l.sin_theta;
    const double k_ring = std::cos(v) / (R + r * std::cos(v)), k_tube = 1 / r;
    l.kappa_r = k_ring * l.wu * l.wu + k_tube * l.wv * l.wv;
    return l;
  }
  /// Central difference of kappa_r along the unit radial direction.
  double dw_kappa_r(double u, double v) const {
    const Local l = local(u, v);
    const double h = 1e-5;
    const double du = l.wu * h / (R + r * std::cos(v)), dv = l.wv * h / r;
    return (local(u + du, v + dv).kappa_r - local(u - du, v - dv).kappa_r) / (2 * h);
  }
};

TEST(SuggestiveContours, TorusLinesLieOnAnalyticLocusWithinTwoPixels) {
  const double R = 1.0, r = 0.4;
  const auto options =
      suggestive_only("eye=0.3,-3.2,1.3;target=0,0,0;up=0,0,1;fov=45;size=320x256");
  const auto torus = make_torus(R, r, 320, 160);
  const RenderResult result = shared_renderer().render(torus, options);
  if (std::getenv("PERSUADE_DUMP_IMAGES") != nullptr)
    write_png("/tmp/torus_contours.png", result.color);

  const AnalyticTorus analytic{R, r, options.camera.eye};
  // Bounding-box diagonal of the torus, as the renderer scales strengths.
  const double diagonal = std::sqrt(2 * std::pow(2 * (R + r), 2) + std::pow(2 * r, 2));
  struct LocusPoint {
    double u_px, v_px;
    bool visible, strong;
  };
  std::vector<LocusPoint> locus;
  const int nu = 2400, nv = 1200;
  for (int i = 0; i < nu; ++i) {
    const double u = 2 * kPi * i / nu;
    double previous = analytic.local(u, 0).kappa_r;
    for (int j = 1; j <= nv; ++j) {
      const double v = 2 * kPi * j / nv;
      const AnalyticTorus::Local l = analytic.local(u, v);
      const bool crossing = (previous < 0) != (l.kappa_r < 0);
      previous = l.kappa_r;
      if (!crossing || l.cos_theta <= 0) continue;
      const double dwk = analytic.dw_kappa_r(u, v);
      if (dwk <= 0) continue;
      const Vec3 p = analytic.point(u, v);
      const ProjectedPoint q = options.camera.project(p);
      if (q.u < 0 || q.v < 0 || q.u >= 320 || q.v >= 256) continue;
      const float depth = result.view_depth[std::size_t(q.v) * 320 + std::size_t(q.u)];
      const bool visible = std::abs(depth - q.view_depth) < 0.02;
      const double strength = dwk * l.sin_theta * diagonal * diagonal;
      locus.push_back({q.u, q.v, visible, strength > 2 * options.contours.threshold});
    }
  }
  ASSERT_GT(locus.size(), 200u);

  const auto ink = ink_pixels(result.color, 128);
  ASSERT_GT(ink.size(), 100u);
  int far_ink = 0;
  for (const auto& [x, y] : ink) {
    double best = 1e9;
    for (const auto& p : locus)
      best = std::min(best, std::hypot(p.u_px - (x + 0.5), p.v_px - (y + 0.5)));
    if (best > 2.0) {
      ++far_ink;
      ADD_FAILURE() << "ink pixel (" << x << ", " << y << ") is " << best << " px from the locus";
    }
  }
  EXPECT_EQ(far_ink, 0) << "of " << ink.size() << " ink pixels";

  int strong_visible = 0, found = 0;
  for (const auto& p : locus) {
    if (!p.visible || !p.strong) continue;
    ++strong_visible;
    bool near = false;
    for (const auto& [x, y] : ink) {
      if (std::hypot(p.u_px - (x + 0.5), p.v_px - (y + 0.5)) <= 2.0) {
        near = true;
        break;
      }
    }
    found += near ? 1 : 0;
  }
  ASSERT_GT(strong_visible, 100);
  EXPECT_GE(found, 0.95 * strong_visible) << found << " of " << strong_visible;
}

/// Fraction of ink pixels of `a` with an ink pixel of `b` within 2 px.
double ink_matched_fraction(const Image& a, const Image& b) {
  const auto ink_a = ink_pixels(a, 128);
  if (ink_a.empty()) return 0;
  int matched = 0;
  for (const auto& [x, y] : ink_a) {
    bool near = false;
    for (int dy = -2; dy <= 2 && !near; ++dy)
      for (int dx = -2; dx <= 2 && !near; ++dx) {
        const int xx = x + dx, yy = y + dy;
        near = xx >= 0 && yy >= 0 && xx < b.width && yy < b.height && b.at(xx, yy) < 128;
      }
    matched += near ? 1 : 0;
  }
  return double(matched) / double(ink_a.size());
}

TEST(SuggestiveContours, BunnyHasContoursStableUnderATinyCameraChange) {
  PERSUADE_REQUIRE_SHARED_DATA();
  const auto bunny =
      filter::read_mesh(persuade::testing::shared_data_dir() / "meshes" / "stanford-bunny.obj");
  Vec3 center;
  double radius = 0;
  bounding_sphere(bunny.V, center, radius);
  const auto camera_at = [&](double angle_deg) {
    const double a = angle_deg * kPi / 180.0, d = 3.0 * radius;
    CameraSpec c;
    c.eye = center + Vec3{d * std::sin(a), 0.2 * d, d * std::cos(a)};
    c.target = center;
    c.fov_deg = 40;
    c.width = 320;
    c.height = 256;
    return c;
  };
  RenderOptions options = suggestive_only("size=320x256");
  options.keep_depth = false;
  options.camera = camera_at(20.0);
  const RenderResult a = shared_renderer().render(bunny, options);
  options.camera = camera_at(20.3);
  const RenderResult b = shared_renderer().render(bunny, options);
  if (std::getenv("PERSUADE_DUMP_IMAGES") != nullptr) write_png("/tmp/bunny_contours.png", a.color);
  EXPECT_GT(ink_pixels(a.color, 128).size(), 150u);  // suggestive contours present
  // 0.3 degrees moves the surface by ~1 px here: the lines move with it.
  EXPECT_GT(ink_matched_fraction(a.color, b.color), 0.85);
  EXPECT_GT(ink_matched_fraction(b.color, a.color), 0.85);
}

}  // namespace
}  // namespace persuade::stimulus
