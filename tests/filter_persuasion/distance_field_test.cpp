#include "persuade/filter/distance_field.hpp"

#include <cmath>
#include <vector>

#include <omp.h>

#include <gtest/gtest.h>

#include "persuade/core/error.hpp"
#include "test_meshes.hpp"

namespace persuade::filter {
namespace {

using testing::make_grid;
using testing::make_icosphere;

RoiSelection sphere_roi(const Mesh& mesh, double x, double y, double z, double r) {
  return select_roi(mesh, RoiSpec::parse("sphere:" + std::to_string(x) + "," + std::to_string(y) +
                                         "," + std::to_string(z) + "," + std::to_string(r)));
}

TEST(DistanceField, OnAPlaneIsTheDistanceToTheCircle) {
  const Mesh plane = make_grid(100, 1.0);  // spacing h = 0.02
  const DistanceField field = compute_distance_field(plane, {sphere_roi(plane, 0, 0, 0, 0.3)});
  ASSERT_EQ(field.region_radius.size(), 1u);
  // r is the distance from the innermost vertex (the centre) to the circle;
  // first order: within half a grid spacing (the field's cusp is there).
  EXPECT_NEAR(field.region_radius[0], 0.3, 0.01);
  double worst = 0;
  for (Eigen::Index v = 0; v < plane.V.rows(); ++v) {
    const double exact = plane.V.row(v).norm() - 0.3;  // signed boundary distance
    if (exact > 2 * 0.3 - 0.05) continue;              // beyond the 3r band edge
    worst = std::max(worst, std::abs(field.dist[v] - field.radius[v] - exact));
  }
  // Fast-marching updates: well below one grid spacing (edge-only Dijkstra
  // would be off by up to 8 % of the distance, ~0.05 here).
  EXPECT_LT(worst, 0.01);
}

TEST(DistanceField, StopsAtThreeRadii) {
  const Mesh plane = make_grid(60, 1.0);
  const DistanceField field = compute_distance_field(plane, {sphere_roi(plane, 0, 0, 0, 0.2)});
  const double r = field.region_radius[0];
  for (Eigen::Index v = 0; v < plane.V.rows(); ++v) {
    const double exact = plane.V.row(v).norm();  // dist = r + (|v| − 0.2) ≈ |v|
    if (exact > 3 * r + 0.05) {
      EXPECT_TRUE(std::isinf(field.dist[v])) << v;
    } else if (exact < 3 * r - 0.05) {
      EXPECT_LT(field.dist[v], 3 * r) << v;
    }
  }
  EXPECT_GT(field.involved_count(), 0);
  EXPECT_EQ(static_cast<std::int64_t>(field.involved_vertices().size()), field.involved_count());
}

TEST(DistanceField, OnASphereCapFollowsGreatCircles) {
  const Mesh sphere = make_icosphere(5);  // 10242 vertices, edge ≈ 0.034
  const double chord = 0.6;
  const double cap_angle = 2 * std::asin(chord / 2);
  const DistanceField field = compute_distance_field(sphere, {sphere_roi(sphere, 0, 0, 1, chord)});
  EXPECT_NEAR(field.region_radius[0], cap_angle, 0.02);  // half an edge
  double worst = 0;
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) {
    const double polar = std::acos(std::clamp(sphere.V(v, 2), -1.0, 1.0));
    if (polar > 2.8 * cap_angle) continue;
    worst = std::max(worst, std::abs(field.dist[v] - polar));  // dist ≈ geodesic from the pole
  }
  EXPECT_LT(worst, 0.02);
}

TEST(DistanceField, TwoThreadsGiveExactlyTheOneThreadField) {
  // The inside and outside passes run side by side on two threads; the
  // gate must make that the sequential field to the last bit, for a cap
  // whose band covers most of the sphere and one that covers a little. The
  // work given to run beside the outside pass runs once either way.
  const Mesh sphere = make_icosphere(6);
  for (const double chord : {0.3, 0.8}) {
    const std::vector<RoiSelection> regions{sphere_roi(sphere, 0, 0, 1, chord)};
    const GeodesicDistanceSolver solver(sphere);
    const int threads = omp_get_max_threads();
    int ran = 0;
    omp_set_num_threads(1);
    const DistanceField serial = solver.distance_field(regions, {}, "mesh", 3.0, [&] { ++ran; });
    omp_set_num_threads(2);
    const DistanceField side_by_side =
        solver.distance_field(regions, {}, "mesh", 3.0, [&] { ++ran; });
    omp_set_num_threads(threads);
    EXPECT_EQ(ran, 2);
    EXPECT_EQ(side_by_side.region_radius, serial.region_radius);
    EXPECT_TRUE((side_by_side.dist.array() == serial.dist.array()).all()) << "chord " << chord;
    EXPECT_EQ(side_by_side.involved_count(), serial.involved_count());
    EXPECT_LT(serial.involved_count(), sphere.V.rows());  // the band stopped somewhere
  }
}

TEST(DistanceField, SeveralRegionsTakeTheNearest) {
  const Mesh plane = make_grid(80, 1.0);
  const DistanceField field = compute_distance_field(
      plane, {sphere_roi(plane, -0.5, 0, 0, 0.2), sphere_roi(plane, 0.5, 0, 0, 0.15)});
  ASSERT_EQ(field.region_radius.size(), 2u);
  EXPECT_NEAR(field.region_radius[0], 0.2, 0.01);
  EXPECT_NEAR(field.region_radius[1], 0.15, 0.01);
  const auto index_of = [](double x, double y) {
    return static_cast<Eigen::Index>(std::lround((y + 1) * 40) * 81 + std::lround((x + 1) * 40));
  };
  EXPECT_EQ(field.region[index_of(-0.5, 0)], 0);
  EXPECT_EQ(field.region[index_of(0.5, 0)], 1);
  // x = 0.075 lies in both bands (0.375 < 2 r0 from region 0's boundary,
  // 0.275 < 2 r1 from region 1's): region 1 is nearer.
  EXPECT_EQ(field.region[index_of(0.075, 0)], 1);
  EXPECT_NEAR(field.dist[index_of(0.075, 0)], field.region_radius[1] + 0.275, 0.01);
  EXPECT_EQ(field.region[index_of(-0.1, 0)], 0);
}

TEST(DistanceField, RegionSelectingNothingIsAnInputError) {
  const Mesh plane = make_grid(10, 1.0);
  try {
    GeodesicDistanceSolver(plane).distance_field({sphere_roi(plane, 0, 0, 5, 0.1)},
                                                 {"sphere:0,0,5,0.1"}, "plane.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "plane.ply: ROI 'sphere:0,0,5,0.1' selects no vertex");
  }
}

TEST(DistanceField, RegionCoveringEverythingIsAnInputError) {
  const Mesh plane = make_grid(10, 1.0);
  try {
    GeodesicDistanceSolver(plane).distance_field({sphere_roi(plane, 0, 0, 0, 5)},
                                                 {"sphere:0,0,0,5"}, "plane.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "plane.ply: ROI 'sphere:0,0,0,5' covers the whole mesh");
  }
}

}  // namespace
}  // namespace persuade::filter
