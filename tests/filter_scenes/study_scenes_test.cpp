// The study's scenes built from the shipped scan, the part ROIs, the
// contact links that let the distance field cross from a figure to the
// floor, and the persuasion filter at its defaults on them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>

#include "persuade/core/data_files.hpp"
#include "persuade/core/error.hpp"
#include "persuade/filter/contacts.hpp"
#include "persuade/filter/persuasion.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/filter/saliency_change.hpp"
#include "persuade/filter/study_scenes.hpp"

namespace persuade::filter {
namespace {

std::map<int, std::int64_t> part_sizes(const Mesh& mesh) {
  std::map<int, std::int64_t> sizes;
  const Eigen::VectorXd& part = mesh.vertex_attributes.at(std::string(kPartAttribute));
  for (Eigen::Index v = 0; v < part.size(); ++v) ++sizes[static_cast<int>(part[v])];
  return sizes;
}

SaliencyChange filtered_change(const Mesh& mesh, const char* roi, FilterMethod method,
                               double lambda_plus, double lambda_minus) {
  PersuasionOptions o;
  o.method = method;
  o.lambda = {lambda_plus, lambda_minus};
  o.prevent_degenerate = true;
  const PersuadeMeshResult r = persuade_mesh(mesh, {RoiSpec::parse(roi)}, {}, o);
  SaliencyBaseline baseline(mesh);
  return baseline.measure(r.V, r.field);
}

TEST(ShippedData, TheArmadilloScanIsFoundAndNormalised) {
  const Mesh figure = study_figure();
  EXPECT_EQ(figure.V.rows(), 26002);
  EXPECT_EQ(figure.F.rows(), 52000);
  EXPECT_NEAR(figure.V.col(1).minCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(figure.V.col(1).maxCoeff(), 1.0, 1e-12);
  // Facing +z after the half turn: the snout (highest z near the top of the
  // head) is in front of the centre.
  EXPECT_GT(figure.V.col(2).maxCoeff(), -figure.V.col(2).minCoeff() - 0.2);
}

TEST(ShippedData, AMissingFileNamesTheFoldersSearched) {
  try {
    data_file("meshes/no-such-model.off");
    FAIL();
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("meshes/no-such-model.off: shipped data file not found"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("PERSUADE_DATA_DIR"), std::string::npos);
  }
}

TEST(StudyScenes, ArmadilloGroupLabelsTheFloorAndEveryFigure) {
  const Mesh scene = armadillo_group(study_figure());
  const auto sizes = part_sizes(scene);
  ASSERT_EQ(sizes.size(), 4u);  // floor + 3
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(sizes.at(k), 26002) << k;
  EXPECT_EQ(connected_components(scene.F, scene.V.rows()).back(), 3);
  EXPECT_EQ(armadillo_group(study_figure()).V, scene.V);  // deterministic
}

TEST(StudyScenes, TheFieldOfAWholeFigureCrossesToTheFloorWhereItStands) {
  const Mesh scene = armadillo_group(study_figure());
  const RoiSelection figure = select_roi(scene, RoiSpec::parse("part:2"));
  const DistanceField field = compute_distance_field(scene, {figure});
  const Eigen::VectorXd& part = scene.vertex_attributes.at("part");
  std::int64_t floor_in_band = 0, neighbour_in_band = 0;
  for (Eigen::Index v = 0; v < part.size(); ++v) {
    if (!std::isfinite(field.dist[v])) continue;
    floor_in_band += part[v] == 0;
    neighbour_in_band += part[v] == 1 || part[v] == 3;
  }
  // r: the farthest point from where the figure touches the scene (its
  // soles on the floor, its hands where they meet the neighbours' hands).
  EXPECT_GT(field.region_radius[0], 0.5);
  EXPECT_LT(field.region_radius[0], 1.6);
  EXPECT_GT(floor_in_band, 1000);
  EXPECT_GT(neighbour_in_band, 1000);  // through the floor to the next figures
}

TEST(ContactLinks, JoinTouchingComponentsOnlyWithinTheGap) {
  Mesh a = grid_plane(5, 1.0), b = grid_plane(5, 1.0);
  b.V.col(0).array() += 1.0 + 0.01;  // a 0.01 gap between the two squares
  Mesh both;
  both.V.resize(50, 3);
  both.V << a.V, b.V;
  both.F.resize(a.F.rows() * 2, 3);
  both.F << a.F, (b.F.array() + 25).matrix();
  const ContactLinks near = contact_links(both, 0.02);
  EXPECT_EQ(near.links.offsets.back(), 10);  // 5 pairs along the seam, both ways
  for (const double length : near.length) EXPECT_NEAR(length, 0.01, 1e-12);
  EXPECT_TRUE(contact_links(both, 0.005).empty());
  EXPECT_TRUE(contact_links(a, 1.0).empty());  // one component: no links
}

TEST(PartRoi, AMeshWithoutPartLabelsIsRefusedByName) {
  RoiOptions options;
  options.source_name = "m.ply";
  try {
    select_roi(grid_plane(4, 1.0), RoiSpec::parse("part:2"), options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "m.ply: ROI 'part:2' needs per-vertex part labels (a 'part' vertex property, "
                 "as the generated scenes carry)");
  }
}

TEST(StudyScenes, ReliefHasFourFiguresOfTheSameSize) {
  const Mesh relief = figure_relief(study_figure());
  const auto sizes = part_sizes(relief);
  ASSERT_EQ(sizes.size(), 5u);
  // The second and third figure (the study's regions) within 5 %.
  EXPECT_NEAR(static_cast<double>(sizes.at(2)) / static_cast<double>(sizes.at(3)), 1.0, 0.05);
  EXPECT_GT(relief.V.col(2).maxCoeff(), 0.08);
  EXPECT_GE(relief.V.col(2).minCoeff(), 0.0);
}

// At the defaults the persuasion filter smooths the ring around a whole
// figure (its saliency falls), and the Gaussian filter's ring is higher.
TEST(StudyScenes, PersuasionAtTheDefaultsLowersTheRingAroundAWholeFigure) {
  const Mesh relief = figure_relief(study_figure());
  const SaliencyChange persuasion =
      filtered_change(relief, "part:2", FilterMethod::persuasion, 0.2, 0.1);
  const SaliencyChange gaussian = filtered_change(relief, "part:2", FilterMethod::gaussian, 0.2, 0.1);
  EXPECT_LT(persuasion.ring_change_pct(), -5.0);
  EXPECT_GT(persuasion.region_change_pct(), 0.0);
  EXPECT_LT(persuasion.ring_change_pct(), gaussian.ring_change_pct() - 10.0);
  const Mesh armadillos = armadillo_group(study_figure());
  const SaliencyChange ring =
      filtered_change(armadillos, "part:1", FilterMethod::persuasion, 0.3, 0.3);
  EXPECT_LT(ring.ring_change_pct(), -5.0);
}

}  // namespace
}  // namespace persuade::filter
