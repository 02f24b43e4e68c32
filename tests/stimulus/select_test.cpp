// Interactive region selection under X (Xvfb in CI) driven by real X input
// (XTest): a scripted brush drag selects the vertices an independent
// computation predicts, the sphere tool centres its ball on the surface
// point clicked, and `persuade select` writes a region file that
// `persuade filter --roi @REGION.toml` reads.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "persuade/core/atomic_output.hpp"
#include "persuade/core/error.hpp"
#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/filter/roi.hpp"
#include "persuade/protocols/region_file.hpp"
#include "persuade/stimulus/region_selector.hpp"
#include "test_support.hpp"
#include "x_display.hpp"

namespace persuade::stimulus {
namespace {

using persuade::testing::ensure_x_display;
using persuade::testing::x_button;
using persuade::testing::x_move_pointer;
using persuade::testing::x_press_key;

const char* kCamera = "eye=0.4,0.3,3;target=0,0,0;up=0,1,0;fov=40;size=320x240";

struct Point {
  int x, y;  // window pixels
};

double distance_to_polyline(double u, double v, const std::vector<Point>& path) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < path.size(); ++k) {
    const Point a = path[k], b = path[k + 1 < path.size() ? k + 1 : k];
    const double au = a.x + 0.5, av = a.y + 0.5, bu = b.x + 0.5, bv = b.y + 0.5;
    const double du = bu - au, dv = bv - av, l2 = du * du + dv * dv;
    const double t = l2 > 0 ? std::clamp(((u - au) * du + (v - av) * dv) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(u - (au + t * du), v - (av + t * dv)));
  }
  return best;
}

/// Sends one scripted action per few frames: actions[i] runs at frame 10 + 3 i
/// (the window is mapped and has processed its first events by then).
struct Script {
  std::vector<std::function<void(const SelectorFrame&)>> actions;
  void operator()(const SelectorFrame& f) const {
    if (f.frame > 2000) x_press_key("Escape");  // never hang the suite
    if (f.frame < 10 || (f.frame - 10) % 3 != 0) return;
    const auto i = std::size_t((f.frame - 10) / 3);
    if (i < actions.size()) actions[i](f);
  }
};

TEST(RegionSelector, BrushDragSelectsTheVisibleVerticesUnderTheSweptDisc) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  const filter::Mesh mesh = filter::icosphere(5);  // 10242 vertices
  RegionSelectorOptions options;
  options.camera = CameraSpec::parse(kCamera);
  options.brush_radius_px = 18;
  std::vector<Point> path;
  for (int k = 0; k <= 12; ++k) path.push_back({110 + 6 * k, 90 + 4 * k});
  Script script;
  script.actions.push_back([&](const SelectorFrame& f) {
    x_move_pointer(f.window_x + path[0].x, f.window_y + path[0].y);
  });
  script.actions.push_back([](const SelectorFrame&) { x_button(1, true); });
  for (std::size_t k = 1; k < path.size(); ++k) {
    script.actions.push_back([&, k](const SelectorFrame& f) {
      x_move_pointer(f.window_x + path[k].x, f.window_y + path[k].y);
    });
  }
  script.actions.push_back([](const SelectorFrame&) { x_button(1, false); });
  script.actions.push_back([](const SelectorFrame&) { x_press_key("Return"); });
  options.on_frame = std::ref(script);
  const RegionSelectionResult result = run_region_selector(mesh, options);
  ASSERT_TRUE(result.saved);
  EXPECT_FALSE(result.sphere);
  EXPECT_EQ(result.camera.to_string(), options.camera.to_string());  // no navigation

  // Independent expectation: the filter's software z-buffer visibility (no
  // GL) and the capsule swept by the brush along the sent pointer path.
  const CameraSpec camera = CameraSpec::parse(kCamera);
  const auto visible = filter::visible_vertices(mesh, camera, default_depth_tolerance(mesh));
  std::int64_t expected = 0, mismatches = 0, mismatches_off_edge = 0;
  for (Eigen::Index i = 0; i < mesh.vertex_count(); ++i) {
    const ProjectedPoint p = camera.project({mesh.V(i, 0), mesh.V(i, 1), mesh.V(i, 2)});
    const double d = distance_to_polyline(p.u, p.v, path);
    const bool want = visible[std::size_t(i)] && d <= options.brush_radius_px;
    expected += want ? 1 : 0;
    if (want != (result.vertices[std::size_t(i)] != 0)) {
      ++mismatches;
      if (std::abs(d - options.brush_radius_px) > 0.5) ++mismatches_off_edge;
    }
  }
  // The projection is the same function on both sides, so only the
  // visibility test (GL depth buffer vs software z-buffer) could differ;
  // on the front of a sphere it does not: exact.
  EXPECT_GT(expected, 100);
  EXPECT_EQ(result.count(), expected);
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(mismatches_off_edge, 0);
}

TEST(RegionSelector, SphereToolCentresTheBallOnTheClickedSurfacePoint) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  const filter::Mesh mesh = filter::icosphere(4);
  RegionSelectorOptions options;
  options.camera = CameraSpec::parse("eye=0,0,3;target=0,0,0;up=0,1,0;fov=40;size=320x240");
  options.tool = SelectTool::sphere;
  options.sphere_radius = 0.3;
  Script script;
  script.actions.push_back(  // the image centre: the ray hits the sphere at (0, 0, 1)
      [](const SelectorFrame& f) { x_move_pointer(f.window_x + 160, f.window_y + 120); });
  script.actions.push_back([](const SelectorFrame&) { persuade::testing::x_click(1); });
  script.actions.push_back([](const SelectorFrame&) { x_press_key("Return"); });
  options.on_frame = std::ref(script);
  const RegionSelectionResult result = run_region_selector(mesh, options);
  ASSERT_TRUE(result.saved);
  ASSERT_TRUE(result.sphere);
  // Pixel (160, 120) has its centre half a pixel off the axis: at 3 units
  // with fov 40 a pixel is 2 * 2 tan(20°) / 240 ≈ 0.006 units; the flat
  // triangles lie within 0.002 of the unit sphere.
  EXPECT_NEAR(result.sphere->center.x, 0.0, 0.01);
  EXPECT_NEAR(result.sphere->center.y, 0.0, 0.01);
  EXPECT_NEAR(result.sphere->center.z, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(result.sphere->radius, 0.3);
  std::int64_t expected = 0;
  for (Eigen::Index i = 0; i < mesh.vertex_count(); ++i) {
    const double d =
        std::hypot(mesh.V(i, 0) - result.sphere->center.x, mesh.V(i, 1) - result.sphere->center.y,
                   mesh.V(i, 2) - result.sphere->center.z);
    expected += d <= 0.3 ? 1 : 0;
  }
  EXPECT_EQ(result.count(), expected);
}

TEST(RegionSelector, EscapeQuitsWithoutSaving) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  RegionSelectorOptions options;
  options.camera = CameraSpec::parse(kCamera);
  Script script;
  script.actions.push_back([](const SelectorFrame&) { x_press_key("Escape"); });
  options.on_frame = std::ref(script);
  EXPECT_FALSE(run_region_selector(filter::icosphere(2), options).saved);
}

TEST(RegionSelector, CameraThatSeesNothingIsBadInput) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  RegionSelectorOptions options;
  options.camera = CameraSpec::parse("eye=0,0,4;target=8,0,4;up=0,1,0;fov=20;size=64x64");
  try {
    run_region_selector(filter::icosphere(2), options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.message(), "the camera sees nothing of the mesh");
  }
}

// The command as a user runs it: a click with the circle brush, Enter; the
// region file then feeds `persuade filter`.
TEST(SelectCommand, ScriptedClickWritesARegionFileThatFilterReads) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  persuade::testing::TempDir dir;
  filter::write_mesh(dir / "ball.ply", filter::icosphere(4));
  persuade::testing::CommandResult select;
  std::thread run([&] {
    select = persuade::testing::run_persuade({"select", (dir / "ball.ply").string(), "--camera",
                                              kCamera, "--brush", "25", "-o",
                                              (dir / "left.toml").string(), "--json"});
  });
  int x = 0, y = 0;
  const bool mapped = persuade::testing::x_wait_for_window(320, 240, 20'000, x, y);
  if (mapped) {
    usleep(300'000);  // let the selector draw its first frame and read the depth back
    x_move_pointer(x + 150, y + 110);
    usleep(100'000);
    persuade::testing::x_click(1);
    usleep(200'000);
    x_press_key("Return");
  }
  run.join();
  ASSERT_TRUE(mapped) << select.err;
  ASSERT_EQ(select.exit_status, 0) << select.err;
  const auto region = protocols::read_region_file(dir / "left.toml");
  EXPECT_EQ(region.camera.to_string(), CameraSpec::parse(kCamera).to_string());
  ASSERT_EQ(region.roi.kind, RoiKind::vertices);
  EXPECT_EQ(region.roi.file, (dir / "left.vertices").string());
  EXPECT_GT(region.selected_vertices, 10);

  const auto filtered = persuade::testing::run_persuade(
      {"filter", (dir / "ball.ply").string(), "--roi", "@" + (dir / "left.toml").string(), "-o",
       (dir / "out.ply").string()});
  ASSERT_EQ(filtered.exit_status, 0) << filtered.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out.ply"));
  // The same selection through the filter's own vertex-list reader.
  const auto selection =
      filter::select_roi(filter::icosphere(4), RoiSpec::parse("vertices:" + region.roi.file));
  EXPECT_EQ(selection.inside_count(), region.selected_vertices);
  // One click of the circle brush selects what the filter's own screen-space
  // spec selects for that camera (its software z-buffer, no GL).
  filter::RoiOptions roi_options;
  roi_options.camera = CameraSpec::parse(kCamera);
  const auto by_spec = filter::select_roi(filter::icosphere(4),
                                          RoiSpec::parse("circle:150.5,110.5,25"), roi_options);
  EXPECT_EQ(by_spec.inside, selection.inside);
}

TEST(SelectCommand, EscapeWritesNothingAndExitsOne) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  persuade::testing::TempDir dir;
  filter::write_mesh(dir / "ball.ply", filter::icosphere(2));
  persuade::testing::CommandResult select;
  std::thread run([&] {
    select = persuade::testing::run_persuade({"select", (dir / "ball.ply").string(), "--camera",
                                              kCamera, "-o", (dir / "r.toml").string()});
  });
  int x = 0, y = 0;
  const bool mapped = persuade::testing::x_wait_for_window(320, 240, 20'000, x, y);
  if (mapped) {
    x_move_pointer(x + 10, y + 10);
    usleep(200'000);
    x_press_key("Escape");
  }
  run.join();
  ASSERT_TRUE(mapped) << select.err;
  EXPECT_EQ(select.exit_status, 1);
  EXPECT_EQ(select.out, "not saved (Escape)\n");
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"ball.ply"});
}

TEST(SelectCommand, NoDisplayIsAOneLineError) {
  persuade::testing::TempDir dir;
  filter::write_mesh(dir / "ball.ply", filter::icosphere(2));
  const char* saved = std::getenv("DISPLAY");
  const std::string display = saved != nullptr ? saved : "";
  unsetenv("DISPLAY");
  const auto r = persuade::testing::run_persuade(
      {"select", (dir / "ball.ply").string(), "-o", (dir / "r.toml").string()});
  if (!display.empty()) setenv("DISPLAY", display.c_str(), 1);
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_EQ(r.err,
            "persuade: glfw backend: no X display (DISPLAY is not set); use --backend egl or run "
            "under xvfb-run\n");
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"ball.ply"});
}

TEST(SelectCommand, CameraThatSeesNothingNamesTheMeshAndWritesNothing) {
  ASSERT_TRUE(ensure_x_display())
      << "no X display and Xvfb could not be started (scripts/deps.sh installs xvfb)";
  persuade::testing::TempDir dir;
  filter::write_mesh(dir / "ball.ply", filter::icosphere(2));
  const auto r = persuade::testing::run_persuade(
      {"select", (dir / "ball.ply").string(), "--camera",
       "eye=0,0,4;target=8,0,4;up=0,1,0;fov=20;size=64x64", "-o", (dir / "r.toml").string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err,
            "persuade: " + (dir / "ball.ply").string() + ": the camera sees nothing of the mesh\n");
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"ball.ply"});
}

TEST(SelectCommand, UnreadableMeshIsBadInput) {
  persuade::testing::TempDir dir;
  persuade::testing::write_text(dir / "broken.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n");
  const auto r = persuade::testing::run_persuade(
      {"select", (dir / "broken.off").string(), "-o", (dir / "r.toml").string()});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err.rfind("persuade: " + (dir / "broken.off").string(), 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(dir.files() == std::vector<std::string>{"broken.off"});
}

TEST(RegionFile, RoundTripsAndResolvesTheVertexListBesideIt) {
  persuade::testing::TempDir dir;
  std::vector<std::uint8_t> selected(10, 0);
  selected[2] = selected[7] = 1;
  const CameraSpec camera = CameraSpec::parse(kCamera);
  protocols::write_region_file(dir / "r.toml", "m.ply", camera, selected, std::nullopt);
  EXPECT_EQ(persuade::testing::read_text(dir / "r.vertices"),
            "# vertices of the region in r.toml (0-based)\n2\n7\n");
  const auto region = protocols::read_region_file(dir / "r.toml");
  EXPECT_EQ(region.mesh, "m.ply");
  EXPECT_EQ(region.selected_vertices, 2);
  EXPECT_EQ(region.roi.to_string(), "vertices:" + (dir / "r.vertices").string());
  std::optional<CameraSpec> from_file;
  const RoiSpec spec = protocols::parse_roi_argument("@r.toml", dir.path(), &from_file);
  EXPECT_EQ(spec.file, (dir / "r.vertices").string());
  ASSERT_TRUE(from_file);
  EXPECT_EQ(from_file->to_string(), camera.to_string());
}

TEST(RegionFile, MissingRoiKeyNamesTheFileAndLine) {
  persuade::testing::TempDir dir;
  persuade::testing::write_text(dir / "r.toml", "camera = \"eye=0,0,3\"\n");
  try {
    protocols::read_region_file(dir / "r.toml");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).find((dir / "r.toml").string()), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("roi"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace persuade::stimulus
