// Renderer behaviour: Lambertian shading against n.l, flat faces, ROI masks
// against analytic footprints, alignment of image sets, determinism, errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <set>

#include "persuade/core/error.hpp"
#include "persuade/stimulus/image.hpp"
#include "persuade/stimulus/renderer.hpp"
#include "procedural_meshes.hpp"
#include "render_test_support.hpp"
#include "test_support.hpp"
#include "x_display.hpp"

namespace persuade::stimulus {
namespace {

using persuade::testing::hit_sphere;
using persuade::testing::make_cube;
using persuade::testing::make_sphere;
using persuade::testing::make_torus;
using persuade::testing::shared_renderer;

CameraSpec front_camera(int width, int height) {
  return CameraSpec::parse("eye=0,0,4;target=0,0,0;up=0,1,0;fov=40;size=" + std::to_string(width) +
                           "x" + std::to_string(height));
}

/// Distance from (x, y) to the nearest pixel where `image` differs from
/// `value` at channel 0, searched up to `limit` pixels; limit + 1 if none.
int distance_to_other(const Image& image, int x, int y, std::uint8_t value, int limit) {
  for (int r = 1; r <= limit; ++r) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= image.width || yy >= image.height) continue;
        if (image.at(xx, yy) != value) return r;
      }
    }
  }
  return limit + 1;
}

TEST(LambertRendering, SphereBrightnessFollowsNDotLWithinTwoLsb) {
  RenderOptions options;
  options.camera = front_camera(320, 256);
  options.msaa_samples = 1;
  options.light.headlight = true;
  options.light.direction = normalized(Vec3{0.5, 0.6, 1.0});
  const auto mesh = make_sphere(1.0, 5);
  const RenderResult result = shared_renderer().render(mesh, options);
  const Vec3 light_world = options.light.direction;  // view basis is the world basis here
  int checked = 0, worst = 0;
  for (int y = 0; y < 256; ++y) {
    for (int x = 0; x < 320; ++x) {
      const auto hit = hit_sphere(options.camera, x, y, {0, 0, 0}, 1.0);
      if (!hit || distance_to_other(result.coverage, x, y, 255, 3) <= 3) continue;
      const double n_dot_l = std::max(0.0, dot(normalized(*hit), light_world));
      const double expected = 255.0 * std::min(1.0, 0.1 + 0.9 * n_dot_l);
      worst = std::max(worst, int(std::lround(std::abs(result.color.at(x, y) - expected))));
      ++checked;
    }
  }
  EXPECT_GT(checked, 20000);
  // 5 subdivisions: interpolated normals are within ~0.2 degrees of the true ones.
  EXPECT_LE(worst, 2);
}

TEST(LambertRendering, FlatShadedCubeShowsThreeFaceIntensities) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=3,2.5,4;target=0,0,0;up=0,1,0;fov=40;size=200x160");
  options.msaa_samples = 1;
  options.flat_shading = true;
  options.light.headlight = false;
  options.light.direction = normalized(Vec3{0.3, 0.9, 0.5});
  options.ambient = 0.05;
  options.diffuse = 0.95;
  const RenderResult result = shared_renderer().render(make_cube(1.0), options);
  std::set<int> values;
  for (int y = 0; y < 160; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (distance_to_other(result.coverage, x, y, 255, 2) <= 2) continue;
      values.insert(result.color.at(x, y));
    }
  }
  // Faces +x, +y, +z with n.l = 0.3, 0.9, 0.5 (each divided by |l| = 1).
  std::set<int> expected;
  const double l_norm = norm(Vec3{0.3, 0.9, 0.5});
  for (double c : {0.3, 0.9, 0.5})
    expected.insert(int(std::lround(255 * (0.05 + 0.95 * c / l_norm))));
  ASSERT_EQ(expected.size(), 3u);
  std::set<int> rounded;
  for (int v : values) {
    bool matched = false;
    for (int e : expected) {
      if (std::abs(v - e) <= 1) {
        rounded.insert(e);
        matched = true;
      }
    }
    EXPECT_TRUE(matched) << "unexpected face intensity " << v;
  }
  EXPECT_EQ(rounded, expected);
}

// MSAA must blend the silhouette and nothing else, all round the mesh,
// also where it leaves the image (only the mesh's screen footprint is
// resolved; renderer_readback.cpp, footprint). A white sphere on black, seen
// orthographically, so its outline is a circle: pixels more than a pixel
// from it are exactly 0 or 255, and those within 0.35 px are blends (the
// four samples straddle the edge there). With --msaa 1 nothing is blended.
int count_blends(const Image& image, const std::vector<std::pair<int, int>>& pixels) {
  int n = 0;
  for (const auto& [x, y] : pixels) n += image.at(x, y) != 0 && image.at(x, y) != 255;
  return n;
}

TEST(AntiAliasing, MsaaBlendsOnlyTheSilhouetteIncludingWhereItLeavesTheImage) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=0,0,4;target=0,0,0;up=0,1,0;ortho=2.5;size=200x160");
  options.background_gray = 0.0;
  options.ambient = 1.0;
  options.diffuse = 0.0;
  const Vec3 centre{1.2, 0.9, 0.0};  // the circle crosses the right and top borders
  const double radius = 0.5;
  const auto mesh = make_sphere(radius, 5, centre.x, centre.y, centre.z);
  const RenderResult aa = shared_renderer().render(mesh, options);
  options.msaa_samples = 1;
  const RenderResult aliased = shared_renderer().render(mesh, options);
  const ProjectedPoint c = options.camera.project(centre);
  const double radius_px = radius / 2.5 * 160;
  std::vector<std::pair<int, int>> near_edge;
  int wrong_away = 0;
  for (int y = 0; y < 160; ++y) {
    for (int x = 0; x < 200; ++x) {
      const double d = std::hypot(x + 0.5 - c.u, y + 0.5 - c.v) - radius_px;
      if (std::abs(d) < 0.35) near_edge.emplace_back(x, y);
      if (std::abs(d) > 1.0) wrong_away += aa.color.at(x, y) != (d < 0 ? 255 : 0);
    }
  }
  ASSERT_GT(near_edge.size(), 50u);
  EXPECT_EQ(wrong_away, 0);
  EXPECT_GE(count_blends(aa.color, near_edge), int(0.9 * double(near_edge.size())));
  EXPECT_EQ(count_blends(aliased.color, near_edge), 0);
}

// The sample count reported (`persuade render --json`, msaa_samples) is the
// one rendered: two requests give the same image exactly when they map to
// the same count (llvmpipe renders 2 and 3 as 4).
TEST(AntiAliasing, EffectiveSamplesNameTheCountRendered) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=2,1.5,3;target=0,0,0;up=0,1,0;fov=35;size=160x120");
  const auto torus = make_torus(1.0, 0.35, 96, 48);
  Renderer& renderer = shared_renderer();
  std::vector<std::pair<int, std::vector<std::uint8_t>>> by_request;
  for (int n : {1, 2, 3, 4, 8}) {
    options.msaa_samples = n;
    by_request.emplace_back(renderer.effective_samples(n), renderer.render(torus, options).color.pixels);
    EXPECT_EQ(renderer.effective_samples(by_request.back().first), by_request.back().first);
  }
  EXPECT_EQ(renderer.effective_samples(1), 1);
  for (const auto& [samples_a, image_a] : by_request) {
    for (const auto& [samples_b, image_b] : by_request) {
      EXPECT_EQ(samples_a == samples_b, image_a == image_b) << samples_a << " vs " << samples_b;
    }
  }
}

// Back faces are culled only for closed, outward-oriented meshes seen from
// outside (renderer_draw.cpp, set_face_culling); these pin the cases where
// culling would be wrong.
filter::Mesh keep_faces(const filter::Mesh& mesh, const std::function<bool(Eigen::Index)>& keep) {
  filter::Mesh out = mesh;
  Eigen::Index n = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (keep(f)) out.F.row(n++) = mesh.F.row(f);
  }
  out.F.conservativeResize(n, 3);
  return out;
}

double face_z(const filter::Mesh& mesh, Eigen::Index f) {
  return (mesh.V(mesh.F(f, 0), 2) + mesh.V(mesh.F(f, 1), 2) + mesh.V(mesh.F(f, 2), 2)) / 3;
}

RenderOptions depth_options() {
  RenderOptions options;
  options.camera = front_camera(160, 128);
  options.msaa_samples = 1;
  options.keep_depth = true;
  return options;
}

TEST(FaceCulling, ClosedSphereImageMatchesAnOpenCopyExceptFillRuleTies) {
  const auto closed = make_sphere(1.0, 4);
  // One face on the far side removed: not closed, so drawn without culling;
  // the hole is hidden behind the near side.
  Eigen::Index farthest = 0;
  for (Eigen::Index f = 1; f < closed.F.rows(); ++f) {
    if (face_z(closed, f) < face_z(closed, farthest)) farthest = f;
  }
  const auto open = keep_faces(closed, [&](Eigen::Index f) { return f != farthest; });
  ASSERT_EQ(open.F.rows(), closed.F.rows() - 1);
  const auto a = shared_renderer().render(closed, depth_options());
  const auto b = shared_renderer().render(open, depth_options());
  int differ = 0;
  for (std::size_t i = 0; i < a.color.pixels.size(); ++i)
    differ += a.color.pixels[i] != b.color.pixels[i];
  EXPECT_LE(differ, 10);  // only pixel centres exactly on a contour edge
  EXPECT_EQ(a.covered_pixels, b.covered_pixels);
}

TEST(FaceCulling, AnOpenMeshShowsItsInsideThroughTheHole) {
  const auto sphere = make_sphere(1.0, 4);
  // The near cap removed: through the hole the camera sees the inside of
  // the far hemisphere, which faces away from it.
  const auto bowl = keep_faces(sphere, [&](Eigen::Index f) { return face_z(sphere, f) < 0.5; });
  const auto r = shared_renderer().render(bowl, depth_options());
  const float centre = r.view_depth[std::size_t(64) * 160 + 80];
  EXPECT_NEAR(centre, 5.0, 0.05);  // eye at z = 4, far side of the sphere at z = -1
}

TEST(FaceCulling, AnInwardOrientedClosedMeshIsDrawnWhole) {
  auto inward = make_sphere(1.0, 4);
  inward.F.col(1).swap(inward.F.col(2));
  const auto r = shared_renderer().render(inward, depth_options());
  const float centre = r.view_depth[std::size_t(64) * 160 + 80];
  EXPECT_NEAR(centre, 3.0, 0.05);  // the near side, not the far one
}

TEST(FaceCulling, ACameraInsideAClosedMeshSeesItsInside) {
  RenderOptions options = depth_options();
  options.camera = CameraSpec::parse("eye=0,0,0.2;target=0,0,-1;up=0,1,0;fov=60;size=160x128");
  const auto r = shared_renderer().render(make_sphere(1.0, 4), options);
  EXPECT_EQ(r.covered_pixels, 160 * 128);
}

TEST(RoiMask, SphereRoiMatchesProjectedCapWithinTwoPixels) {
  RenderOptions options;
  options.camera = front_camera(400, 320);
  const auto mesh = make_sphere(1.0, 6);
  const RoiSpec roi = RoiSpec::parse("sphere:0.3,0.2,0.93,0.35");
  const VertexSelection selection = select_vertices(mesh, roi);
  const RenderResult result = shared_renderer().render(mesh, options, &selection);
  ASSERT_FALSE(result.roi_mask.empty());
  Image expected(400, 320, 1);
  std::int64_t expected_count = 0;
  for (int y = 0; y < 320; ++y) {
    for (int x = 0; x < 400; ++x) {
      const auto hit = hit_sphere(options.camera, x, y, {0, 0, 0}, 1.0);
      const bool inside = hit && norm(*hit - roi.center) <= roi.radius;
      expected.at(x, y) = inside ? 255 : 0;
      expected_count += inside ? 1 : 0;
    }
  }
  int worst = 0;
  for (int y = 0; y < 320; ++y) {
    for (int x = 0; x < 400; ++x) {
      if (result.roi_mask.at(x, y) == expected.at(x, y)) continue;
      worst = std::max(worst, distance_to_other(expected, x, y, expected.at(x, y), 10));
    }
  }
  EXPECT_GT(expected_count, 3000);
  EXPECT_NEAR(double(result.roi_pixels), double(expected_count), 0.05 * expected_count);
  EXPECT_LE(worst, 2) << "mask pixel farther than 2 px from the analytic cap boundary";
}

TEST(RoiMask, ScreenCircleMasksOnlyCoveredPixels) {
  RenderOptions options;
  options.camera = front_camera(200, 160);
  const RoiSpec circle = RoiSpec::parse("circle:100,80,30");
  const RenderResult result =
      shared_renderer().render(make_sphere(1.0, 4), options, nullptr, &circle);
  EXPECT_NEAR(double(result.roi_pixels), 3.14159265 * 30 * 30, 60);
  const RoiSpec off_mesh = RoiSpec::parse("circle:5,5,4");
  const RenderResult empty =
      shared_renderer().render(make_sphere(1.0, 4), options, nullptr, &off_mesh);
  EXPECT_EQ(empty.roi_pixels, 0);
}

TEST(ImageSets, FilteredMeshLinesUpWithOriginalOutsideTheChangedRegion) {
  RenderOptions options;
  options.camera = front_camera(256, 200);
  options.camera.near_plane = 2.0;  // one set of planes for the whole set
  options.camera.far_plane = 6.0;
  const auto original = make_sphere(1.0, 5);
  auto filtered = original;
  const Vec3 bump{0.0, 0.0, 1.0};
  for (Eigen::Index i = 0; i < filtered.vertex_count(); ++i) {
    const Vec3 p{filtered.V(i, 0), filtered.V(i, 1), filtered.V(i, 2)};
    const double d = norm(p - bump);
    if (d < 0.3) filtered.V.row(i) *= 1.0 + 0.05 * (1 - d / 0.3);
  }
  const RenderResult a = shared_renderer().render(original, options);
  const RenderResult b = shared_renderer().render(filtered, options);
  // The bump covers |p - (0,0,1)| < 0.3; its image lies within ~50 px of the centre.
  int differing_far = 0, differing_near = 0;
  for (int y = 0; y < 200; ++y) {
    for (int x = 0; x < 256; ++x) {
      const bool differ = a.color.at(x, y) != b.color.at(x, y);
      const double r = std::hypot(x + 0.5 - 128, y + 0.5 - 100);
      (r > 50 ? differing_far : differing_near) += differ ? 1 : 0;
    }
  }
  EXPECT_EQ(differing_far, 0);
  EXPECT_GT(differing_near, 100);
  EXPECT_EQ(a.coverage.pixels, b.coverage.pixels);
}

TEST(Determinism, SameInputGivesIdenticalBytes) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=2,1.5,3;target=0,0,0;up=0,1,0;fov=35;size=160x120");
  const auto torus = make_torus(1.0, 0.35, 96, 48);
  const RenderResult a = shared_renderer().render(torus, options);
  const RenderResult b = shared_renderer().render(torus, options);
  EXPECT_EQ(a.color.pixels, b.color.pixels);
}

// Outside the mesh's screen footprint the image is not read from GL but
// written with the byte the driver's clear gives: it must equal the
// background inside the footprint (resolved from the samples) and in the
// single-sample image (read whole from GL), for any gray level.
TEST(Background, OutsideTheFootprintEqualsTheClearedBackground) {
  RenderOptions options;
  options.camera = front_camera(160, 120);
  // A small sphere off the centre: its footprint is its bounding box's
  // projection, whose corners the sphere does not cover.
  const auto sphere = make_sphere(0.4, 4, 0.8, 0.3, 0.0);
  for (double gray : {0.0, 0.2, 0.3137, 0.5, 0.77, 0.99805, 1.0}) {
    options.background_gray = gray;
    options.msaa_samples = 4;
    const RenderResult aa = shared_renderer().render(sphere, options);
    options.msaa_samples = 1;
    const RenderResult aliased = shared_renderer().render(sphere, options);
    const ProjectedPoint c = options.camera.project({0.8, 0.3, 0.0});
    const double corner_offset_px = 0.37 / std::tan(20.0 * M_PI / 180.0) / 4.0 * 60.0;
    const int inside_x = int(c.u + corner_offset_px), inside_y = int(c.v + corner_offset_px);
    ASSERT_EQ(aa.coverage.at(inside_x, inside_y), 0) << "the probe pixel is on the sphere";
    const std::uint8_t outside = aa.color.at(0, 0);
    EXPECT_EQ(aa.color.at(inside_x, inside_y), outside) << gray;
    EXPECT_EQ(aliased.color.at(0, 0), outside) << gray;
    EXPECT_EQ(aliased.color.at(inside_x, inside_y), outside) << gray;
  }
}

// The resolve target is not cleared between images: a small mesh after a
// frame-filling one gives the bytes a fresh renderer gives.
TEST(Background, AnEarlierLargerImageLeavesNoTrace) {
  RenderOptions options;
  options.camera = front_camera(160, 120);
  const auto sphere = make_sphere(0.4, 4, 0.8, 0.3, 0.0);
  const auto torus = make_torus(1.6, 0.6, 96, 48);
  Renderer fresh(GlBackend::egl);
  const RenderResult want = fresh.render(sphere, options);
  shared_renderer().render(torus, options);
  const RenderResult got = shared_renderer().render(sphere, options);
  EXPECT_EQ(got.color.pixels, want.color.pixels);
  EXPECT_EQ(got.coverage.pixels, want.coverage.pixels);
  EXPECT_EQ(got.covered_pixels, want.covered_pixels);
}

TEST(Projection, CameraSpecProjectLandsOnRenderedVertexDepth) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=0.5,0.7,3.5;target=0,0,0;up=0,1,0;fov=45;size=300x200");
  options.keep_depth = true;
  options.msaa_samples = 1;
  const auto mesh = make_sphere(1.0, 5);
  const RenderResult result = shared_renderer().render(mesh, options);
  const Vec3 forward = normalized(options.camera.target - options.camera.eye);
  int checked = 0;
  for (Eigen::Index i = 0; i < mesh.vertex_count(); i += 37) {
    const Vec3 p{mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)};
    const Vec3 to_eye = normalized(options.camera.eye - p);
    if (dot(p, to_eye) < 0.3) continue;  // clearly visible vertices only
    const ProjectedPoint q = options.camera.project(p);
    const int x = int(std::floor(q.u)), y = int(std::floor(q.v));
    ASSERT_EQ(result.coverage.at(x, y), 255) << "vertex " << i << " projects off the mesh";
    // The pixel centre sees the sphere within the faceting error (~2e-4).
    const auto hit = hit_sphere(options.camera, x, y, {0, 0, 0}, 1.0);
    ASSERT_TRUE(hit.has_value());
    const double expected = dot(*hit - options.camera.eye, forward);
    const float depth = result.view_depth[std::size_t(y) * 300 + std::size_t(x)];
    EXPECT_NEAR(depth, expected, 2e-3) << "vertex " << i;
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(RenderErrors, CameraLookingAwaySeesNothing) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=0,0,4;target=0,0,8;up=0,1,0;fov=40;size=64x64");
  try {
    shared_renderer().render(make_sphere(1.0, 2), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "the camera sees nothing: the mesh is behind the camera");
  }
  options.camera = CameraSpec::parse("eye=0,0,4;target=10,0,4.2;up=0,1,0;fov=20;size=64x64");
  try {
    shared_renderer().render(make_sphere(1.0, 2), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "the camera sees nothing of the mesh");
  }
}

TEST(Backends, GlfwWithoutDisplayFailsWithOneLineMessage) {
  const char* saved = std::getenv("DISPLAY");
  const std::string display = saved != nullptr ? saved : "";
  unsetenv("DISPLAY");
  try {
    Renderer renderer(GlBackend::glfw);
    FAIL() << "expected RunError";
  } catch (const RunError& e) {
    EXPECT_STREQ(e.what(),
                 "glfw backend: no X display (DISPLAY is not set); use --backend egl or run under "
                 "xvfb-run");
  }
  if (saved != nullptr) setenv("DISPLAY", display.c_str(), 1);
}

TEST(Backends, GlfwAndEglImagesAgreeWithinOneLsb) {
  // Starts a private Xvfb when there is no display, like the presenter tests.
  ASSERT_TRUE(persuade::testing::ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=2,1.5,3;target=0,0,0;up=0,1,0;fov=35;size=160x120");
  const auto torus = make_torus(1.0, 0.35, 96, 48);
  Renderer glfw_renderer(GlBackend::glfw);
  const RenderResult a = glfw_renderer.render(torus, options);
  const RenderResult b = shared_renderer().render(torus, options);
  int worst = 0;
  for (std::size_t i = 0; i < a.color.pixels.size(); ++i) {
    worst = std::max(worst, std::abs(int(a.color.pixels[i]) - int(b.color.pixels[i])));
  }
  EXPECT_LE(worst, 1);
}

TEST(GoldenImages, TorusLambertMatchesGoldenWithinOneLsb) {
  RenderOptions options;
  options.camera = CameraSpec::parse("eye=2,1.5,3;target=0,0,0;up=0,1,0;fov=35;size=96x72");
  const RenderResult result = shared_renderer().render(make_torus(1.0, 0.35, 96, 48), options);
  const auto golden_path = persuade::testing::test_data_dir() / "stimulus" / "torus_lambert.png";
  if (std::getenv("PERSUADE_UPDATE_GOLDEN") != nullptr) write_png(golden_path, result.color);
  const Image golden = read_png(golden_path, 3);
  ASSERT_EQ(golden.width, 96);
  ASSERT_EQ(golden.height, 72);
  int worst = 0;
  for (std::size_t i = 0; i < golden.pixels.size(); ++i) {
    worst = std::max(worst, std::abs(int(golden.pixels[i]) - int(result.color.pixels[i])));
  }
  EXPECT_LE(worst, 1);
}

}  // namespace
}  // namespace persuade::stimulus
