// `persuade render` as a user runs it: outputs, masks, JSON, and the
// one-line errors with exit status 2 and no partial files.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "persuade/filter/mesh_io.hpp"
#include "persuade/stimulus/image.hpp"
#include "procedural_meshes.hpp"
#include "test_support.hpp"

namespace persuade::stimulus {
namespace {

using persuade::testing::run_persuade;
using persuade::testing::TempDir;

const char* kCamera = "eye=0,0,4;target=0,0,0;up=0,1,0;fov=40;size=160x128";

TEST(RenderCommand, ImageSetWithMasksLinesUpAndReportsJson) {
  TempDir dir;
  const auto original = persuade::testing::make_sphere(1.0, 4);
  auto bumped = original;
  for (Eigen::Index i = 0; i < bumped.vertex_count(); ++i) {
    if (bumped.V(i, 2) > 0.95) bumped.V.row(i) *= 1.03;
  }
  filter::write_mesh(dir / "a.ply", original);
  filter::write_mesh(dir / "b.ply", bumped);
  const auto r =
      run_persuade({"render", (dir / "a.ply").string(), (dir / "b.ply").string(), "-o",
                    (dir / "a.png").string(), "-o", (dir / "b.png").string(), "--camera", kCamera,
                    "--roi", "sphere:0,0,1,0.3", "--roi-mask", (dir / "a_mask.png").string(),
                    "--roi-mask", (dir / "b_mask.png").string(), "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  ASSERT_EQ(json["images"].size(), 2u);
  EXPECT_EQ(json["gamma"], 1.0);
  EXPECT_GT(json["images"][0]["roi_pixels"].get<int>(), 500);
  const Image a = read_png(dir / "a.png", 3), b = read_png(dir / "b.png", 3);
  const Image mask = read_png(dir / "a_mask.png", 1);
  EXPECT_EQ(a.width, 160);
  EXPECT_EQ(mask.height, 128);
  // Outside the bumped cap (|p - (0,0,1)| < ~0.32, plus one ring of triangles and their normals:
  // within 35 px) the images agree.
  int far_differences = 0;
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 160; ++x)
      if (std::hypot(x + 0.5 - 80, y + 0.5 - 64) > 35 && a.at(x, y) != b.at(x, y))
        ++far_differences;
  EXPECT_EQ(far_differences, 0);
}

TEST(RenderCommand, UnreadableMeshIsBadInputAndWritesNothing) {
  TempDir dir;
  persuade::testing::write_text(dir / "broken.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  const auto r =
      run_persuade({"render", (dir / "broken.off").string(), "-o", (dir / "out.png").string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err.rfind("persuade: " + (dir / "broken.off").string(), 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"broken.off"});
}

TEST(RenderCommand, CameraThatSeesNothingIsBadInput) {
  TempDir dir;
  filter::write_mesh(dir / "s.ply", persuade::testing::make_sphere(1.0, 2));
  const auto r = run_persuade({"render", (dir / "s.ply").string(), "-o", (dir / "out.png").string(),
                               "--camera", "eye=0,0,4;target=8,0,4;up=0,1,0;fov=20;size=64x64"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err,
            "persuade: " + (dir / "s.ply").string() + ": the camera sees nothing of the mesh\n");
  EXPECT_FALSE(std::filesystem::exists(dir / "out.png"));
}

TEST(RenderCommand, InvisibleRoiIsBadInputAndLeavesNoImageOrMask) {
  TempDir dir;
  filter::write_mesh(dir / "s.ply", persuade::testing::make_sphere(1.0, 3));
  const auto r = run_persuade({"render", (dir / "s.ply").string(), "-o", (dir / "out.png").string(),
                               "--camera", kCamera, "--roi", "sphere:0,0,-1,0.2", "--roi-mask",
                               (dir / "mask.png").string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "persuade: " + (dir / "s.ply").string() +
                       ": ROI 'sphere:0,0,-1,0.2' is not visible from the camera (empty mask)\n");
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"s.ply"});
}

TEST(RenderCommand, GlfwBackendWithoutDisplayIsAOneLineErrorAndWritesNothing) {
  TempDir dir;
  filter::write_mesh(dir / "s.ply", persuade::testing::make_sphere(1.0, 2));
  const char* saved = std::getenv("DISPLAY");
  const std::string display = saved != nullptr ? saved : "";
  unsetenv("DISPLAY");
  const auto r = run_persuade({"render", (dir / "s.ply").string(), "-o", (dir / "out.png").string(),
                               "--backend", "glfw"});
  if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.err,
            "persuade: glfw backend: no X display (DISPLAY is not set); use --backend egl or run "
            "under xvfb-run\n");
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"s.ply"});
}

TEST(RenderCommand, ContourThresholdMustBePositive) {
  const auto r = run_persuade(
      {"render", "x.ply", "-o", "x.png", "--style", "contours", "--contour-threshold", "0"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "persuade: --contour-threshold: must be positive\n");
}

TEST(RenderCommand, OutputCountMustMatchInputs) {
  TempDir dir;
  filter::write_mesh(dir / "s.ply", persuade::testing::make_sphere(1.0, 2));
  const auto r = run_persuade({"render", (dir / "s.ply").string(), (dir / "s.ply").string(), "-o",
                               (dir / "out.png").string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err,
            "persuade: render: 2 input mesh(es) but 1 output image(s); give one -o per input\n");
}

TEST(RenderCommand, UnknownStyleSuggestsTheNearestOne) {
  const auto r = run_persuade({"render", "x.ply", "-o", "x.png", "--style", "contour"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err,
            "persuade: unknown style 'contour' (expected lambert, contours or silhouette; did you "
            "mean 'contours'?)\n");
}

}  // namespace
}  // namespace persuade::stimulus
