// `persuade filter` as a user runs it: outputs, --json and bad input.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "persuade/filter/mesh_io.hpp"
#include "test_meshes.hpp"
#include "test_support.hpp"

namespace persuade::filter {
namespace {

using persuade::testing::run_persuade;
using persuade::testing::TempDir;

std::string write_test_mesh(const TempDir& dir, const Mesh& mesh, const std::string& name) {
  const std::string path = (dir / name).string();
  write_mesh(path, mesh);
  return path;
}

void expect_input_error(const std::vector<std::string>& args, const std::string& message,
                        const std::filesystem::path& output) {
  const auto r = run_persuade(args);
  EXPECT_EQ(r.exit_status, 2) << r.err;
  EXPECT_EQ(r.err, "persuade: " + message + "\n");
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(std::filesystem::exists(output));
}

TEST(FilterCommand, GolfBallCapSaliencyRisesAndJsonHasTheContractFields) {
  TempDir dir;
  // 40,962 vertices (edge ≈ 0.017). σ_c = 0.05 ≈ 5ε ties the bilateral
  // neighbourhood to Lee's saliency scales (2ε…6ε), as §5.1 asks; with the
  // default σ_c = ε the rise is only +3.7 % here (docs/filter.md).
  const std::string in = write_test_mesh(dir, testing::make_dimpled_sphere(6), "golf.ply");
  const auto out = dir / "out.ply";
  const auto r = run_persuade({"filter", in, "-o", out.string(), "--roi", "sphere:0,0,1,0.6",
                               "--lambda-plus", "0.2", "--lambda-minus", "0.2", "--sigma-c",
                               "0.05", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"vertices", "vertices_involved", "iterations", "seconds",
                          "saliency_seconds", "roi_saliency_before", "roi_saliency_after",
                          "roi_saliency_change_pct", "degenerate_triangles"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["vertices"], 40962);
  EXPECT_EQ(j["iterations"], 5);
  EXPECT_GT(j["vertices_involved"].get<int>(), 1000);
  EXPECT_LT(j["vertices_involved"].get<int>(), 40962);
  EXPECT_EQ(j["degenerate_triangles"], 0);
  // The paper reports +101.6 % on its golf ball; see docs/filter.md for ours.
  EXPECT_GT(j["roi_saliency_change_pct"].get<double>(), 20.0);  // measured +34.7 %
  RecordProperty("roi_saliency_change_pct",
                 std::to_string(j["roi_saliency_change_pct"].get<double>()));
  const Mesh written = read_mesh(out);
  EXPECT_EQ(written.V.rows(), 40962);
  EXPECT_TRUE(written.vertex_attributes.count("delta_c"));
  EXPECT_TRUE(written.vertex_attributes.count("dist"));
}

TEST(FilterCommand, RoiThatSelectsNothingIsBadInput) {
  TempDir dir;
  const std::string in = write_test_mesh(dir, testing::make_icosphere(2), "ball.ply");
  expect_input_error({"filter", in, "-o", (dir / "o.ply").string(), "--roi", "sphere:0,0,5,0.1"},
                     in + ": ROI 'sphere:0,0,5,0.1' selects no vertex", dir / "o.ply");
}

TEST(FilterCommand, RoiThatCoversTheWholeMeshIsBadInput) {
  TempDir dir;
  const std::string in = write_test_mesh(dir, testing::make_icosphere(2), "ball.ply");
  expect_input_error({"filter", in, "-o", (dir / "o.ply").string(), "--roi", "sphere:0,0,0,3"},
                     in + ": ROI 'sphere:0,0,0,3' covers the whole mesh", dir / "o.ply");
}

TEST(FilterCommand, LambdaOutOfRangeIsBadInputUnlessForced) {
  TempDir dir;
  const std::string in = write_test_mesh(dir, testing::make_icosphere(2), "ball.ply");
  expect_input_error({"filter", in, "-o", (dir / "o.ply").string(), "--roi", "sphere:0,0,1,0.5",
                      "--lambda-plus", "0.4"},
                     "lambda out of range: need 0.1 <= lambda-minus <= lambda-plus <= 0.3 (got "
                     "lambda-plus 0.4, lambda-minus 0.2); use --force to override",
                     dir / "o.ply");
  const auto r = run_persuade({"filter", in, "-o", (dir / "o.ply").string(), "--roi",
                               "sphere:0,0,1,0.5", "--lambda-plus", "0.4", "--force"});
  EXPECT_EQ(r.exit_status, 0) << r.err;
}

TEST(FilterCommand, ZeroAreaFacesAreBadInput) {
  TempDir dir;
  Mesh mesh = testing::make_icosphere(2);
  mesh.V.row(mesh.F(5, 1)) = mesh.V.row(mesh.F(5, 0));  // collapses the faces sharing that edge
  const std::string in = write_test_mesh(dir, mesh, "flat.ply");
  const auto r =
      run_persuade({"filter", in, "-o", (dir / "o.ply").string(), "--roi", "sphere:0,0,1,0.5"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err.rfind("persuade: " + in + ": face ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("zero-area faces); the persuasion filter needs proper triangles\n"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.ply"));
}

}  // namespace
}  // namespace persuade::filter
