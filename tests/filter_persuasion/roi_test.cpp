#include "persuade/filter/roi.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "persuade/core/error.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

namespace persuade::filter {
namespace {

using testing::make_icosphere;

const CameraSpec kFront = CameraSpec::parse("eye=0,0,4;target=0,0,0;up=0,1,0;fov=40;size=400x300");

TEST(Roi, SphereSelectsVerticesInsideTheBall) {
  const Mesh sphere = make_icosphere(3);
  const RoiSelection s = select_roi(sphere, RoiSpec::parse("sphere:0,0,1,0.5"));
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) {
    const double d = (sphere.V.row(v) - Eigen::RowVector3d(0, 0, 1)).norm();
    EXPECT_EQ(s.inside[v], d < 0.5 ? 1 : 0);
    EXPECT_NEAR(s.level[v], d - 0.5, 1e-12);
  }
}

TEST(Roi, CircleThroughTheCameraSelectsOnlyVisibleVertices) {
  const Mesh sphere = make_icosphere(4);
  // A brush over the whole silhouette. From an eye at distance 4 the
  // visible cap is z > 1/4 (the tangent cone), everything else is hidden.
  const RoiSelection s = select_roi(sphere, RoiSpec::parse("circle:200,150,140"), {kFront});
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) {
    if (sphere.V(v, 2) > 0.3) {
      EXPECT_EQ(s.inside[v], 1) << v;
    } else if (sphere.V(v, 2) < 0.2) {
      EXPECT_EQ(s.inside[v], 0) << v;
    }
  }
}

TEST(Roi, SmallCircleSelectsTheCapUnderTheBrush) {
  const Mesh sphere = make_icosphere(4);
  const RoiSelection s = select_roi(sphere, RoiSpec::parse("circle:200,150,30"), {kFront});
  EXPECT_GT(s.inside_count(), 10);
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) {
    const ProjectedPoint p = kFront.project({sphere.V(v, 0), sphere.V(v, 1), sphere.V(v, 2)});
    const bool under = std::hypot(p.u - 200, p.v - 150) < 30 && sphere.V(v, 2) > 0;
    EXPECT_EQ(s.inside[v], under ? 1 : 0) << v;
  }
}

TEST(Roi, RectangleNeedsACamera) {
  const Mesh sphere = make_icosphere(1);
  try {
    select_roi(sphere, RoiSpec::parse("rect:0,0,10,10"));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ROI 'rect:0,0,10,10' is in screen pixels and needs --camera");
  }
  const RoiSelection s = select_roi(sphere, RoiSpec::parse("rect:0,0,400,300"), {kFront});
  EXPECT_GT(s.inside_count(), 0);
}

TEST(Roi, VertexFileListsIndicesAndReportsBadLines) {
  const Mesh sphere = make_icosphere(1);  // 42 vertices
  persuade::testing::TempDir dir;
  persuade::testing::write_text(dir / "ok.txt", "# chosen\n3\n\n7\n");
  const RoiSelection s =
      select_roi(sphere, RoiSpec::parse("vertices:" + (dir / "ok.txt").string()));
  EXPECT_EQ(s.inside_count(), 2);
  EXPECT_EQ(s.inside[3], 1);
  EXPECT_EQ(s.inside[7], 1);

  persuade::testing::write_text(dir / "bad.txt", "3\nfour\n");
  try {
    select_roi(sphere, RoiSpec::parse("vertices:" + (dir / "bad.txt").string()));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "bad.txt").string() + ":2: expected a vertex index, got 'four'");
  }
  persuade::testing::write_text(dir / "range.txt", "42\n");
  try {
    select_roi(sphere, RoiSpec::parse("vertices:" + (dir / "range.txt").string()));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "range.txt").string() +
                                         ":1: vertex index 42 out of range (mesh has 42 vertices)");
  }
}

}  // namespace
}  // namespace persuade::filter
