// Renderer::render_vertex_values, the mode behind the mesh-saliency image.
#include <gtest/gtest.h>

#include <cmath>

#include "persuade/core/error.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/stimulus/renderer.hpp"

namespace persuade::stimulus {
namespace {

RenderOptions sphere_view() {
  RenderOptions o;
  o.camera = CameraSpec::parse("eye=0,0,3.5;target=0,0,0;up=0,1,0;fov=40;size=160x128");
  return o;
}

TEST(VertexValuesTest, ConstantValuesCoverTheSurfaceAndNothingElse) {
  Renderer renderer(GlBackend::egl);
  const auto mesh = filter::icosphere(3);
  const int handle = renderer.upload(mesh);
  const std::vector<float> half(static_cast<std::size_t>(mesh.vertex_count()), 0.5f);
  const auto values = renderer.render_vertex_values(handle, sphere_view(), half);
  // Coverage sampled at pixel centres, like the value pass (with MSAA the
  // colour pass counts a pixel covered when half its samples are).
  RenderOptions centre_sampled = sphere_view();
  centre_sampled.msaa_samples = 1;
  const auto coverage = renderer.render(handle, centre_sampled).coverage;
  ASSERT_EQ(values.size(), 160u * 128u);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 160; ++x) {
      const float v = values[static_cast<std::size_t>(y) * 160 + x];
      if (coverage.at(x, y)) {
        EXPECT_NEAR(v, 0.5f, 1.0 / 65535) << x << "," << y;
      } else {
        EXPECT_TRUE(std::isnan(v)) << x << "," << y;
      }
    }
  }
}

TEST(VertexValuesTest, ValuesFollowTheSurfaceAndAreClamped) {
  Renderer renderer(GlBackend::egl);
  const auto mesh = filter::icosphere(4);
  const int handle = renderer.upload(mesh);
  // v = x-coordinate mapped to [-0.5, 1.5]: clamped to [0, 1] on screen.
  std::vector<float> ramp;
  for (Eigen::Index i = 0; i < mesh.vertex_count(); ++i)
    ramp.push_back(static_cast<float>(0.5 + mesh.V(i, 0)));
  const auto values = renderer.render_vertex_values(handle, sphere_view(), ramp);
  const float left = values[64 * 160 + 50], centre = values[64 * 160 + 80],
              right = values[64 * 160 + 110];
  EXPECT_LT(left, centre);
  EXPECT_LT(centre, right);
  EXPECT_NEAR(centre, 0.5, 0.02);
  for (float v : values) {
    if (!std::isnan(v)) {
      EXPECT_GE(v, 0.0f);
      EXPECT_LE(v, 1.0f);
    }
  }
  EXPECT_THROW(renderer.render_vertex_values(handle, sphere_view(), std::vector<float>(3, 0.f)),
               RunError);
}

}  // namespace
}  // namespace persuade::stimulus
