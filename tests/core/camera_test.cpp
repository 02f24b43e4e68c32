#include <gtest/gtest.h>

#include "persuade/core/camera.hpp"
#include "persuade/core/error.hpp"

using persuade::CameraSpec;
using persuade::Vec3;

TEST(CameraSpec, TargetProjectsToImageCentre) {
  const auto c = CameraSpec::parse("eye=0,0,5;target=0,0,0;up=0,1,0;fov=40;size=640x480");
  const auto p = c.project({0, 0, 0});
  EXPECT_TRUE(p.in_front);
  EXPECT_DOUBLE_EQ(p.u, 320);
  EXPECT_DOUBLE_EQ(p.v, 240);
  EXPECT_DOUBLE_EQ(p.view_depth, 5);
  // +y in the world is up on screen, i.e. smaller v.
  EXPECT_LT(c.project({0, 1, 0}).v, 240);
  EXPECT_GT(c.project({1, 0, 0}).u, 320);
}

TEST(CameraSpec, ProjectMatchesTheGlMatrices) {
  const auto c = CameraSpec::parse("eye=1,2,6;target=0.2,0,0;up=0,1,0;fov=35;size=1280x1024");
  const Vec3 w{0.3, -0.4, 0.7};
  const auto clip = c.projection_matrix(0.1, 100) * (c.view_matrix() * std::array<double, 4>{w.x, w.y, w.z, 1});
  const double u = (clip[0] / clip[3] + 1) / 2 * 1280;
  const double v = (1 - clip[1] / clip[3]) / 2 * 1024;
  const auto p = c.project(w);
  EXPECT_NEAR(p.u, u, 1e-9);
  EXPECT_NEAR(p.v, v, 1e-9);
}

TEST(CameraSpec, PixelRayPassesThroughTheProjectedPoint) {
  for (const char* spec : {"eye=1,2,6;target=0,0,0;up=0,1,0;fov=35;size=800x600",
                           "eye=0,0,6;target=0,0,0;up=0,1,0;size=800x600;ortho=3"}) {
    const auto c = CameraSpec::parse(spec);
    const Vec3 w{0.3, -0.4, 0.7};
    const auto p = c.project(w);
    Vec3 o, d;
    c.pixel_ray(p.u, p.v, o, d);
    const Vec3 to_w = w - o;
    const double along = persuade::dot(to_w, d);
    EXPECT_NEAR(persuade::norm(to_w - d * along), 0.0, 1e-9) << spec;
  }
}

TEST(CameraSpec, RoundTripsThroughItsString) {
  const auto c = CameraSpec::parse("eye=1,2,6;target=0.25,0,0;up=0,0,1;fov=35;size=1280x1024;ortho=2.5");
  EXPECT_EQ(CameraSpec::parse(c.to_string()).to_string(), c.to_string());
}

TEST(CameraSpec, UnknownKeySuggestsTheNearestOne) {
  try {
    CameraSpec::parse("eye=0,0,5;fvo=30");
    FAIL();
  } catch (const persuade::InputError& e) {
    EXPECT_STREQ(e.what(), "camera spec: unknown key 'fvo' (did you mean 'fov'?)");
  }
  EXPECT_THROW(CameraSpec::parse("eye=0,0,0;target=0,0,0"), persuade::InputError);
  EXPECT_THROW(CameraSpec::parse("eye=0,5,0;target=0,0,0;up=0,1,0"), persuade::InputError);
  EXPECT_THROW(CameraSpec::parse("size=0x10"), persuade::InputError);
}
