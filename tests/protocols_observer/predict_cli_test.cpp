// `persuade predict` end to end on a reduced protocol (one image set of a
// small sphere, 320 x 256 stimuli, 1 s per image): stimuli with
// mesh-saliency images are built, the JSON carries every cell, the sweep
// builds one folder per value, and bad options fail with one line, exit 2.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "persuade/filter/mesh_io.hpp"
#include "persuade/filter/procedural.hpp"
#include "persuade/stimulus/image.hpp"
#include "test_support.hpp"

namespace {

using persuade::testing::run_persuade;

constexpr const char* kProtocol = R"(
[study]
name = "predict-cli-test"
tracker = "sim:?rate=60"

[display]
resolution = [320, 256]
size_mm = [337.9, 270.3]
distance_mm = 609.6

[timing]
stimulus_ms = 1000

[stimuli]
directory = "stimuli"
size = [320, 256]

[[image_set]]
name = "ball"
mesh = "sphere.ply"
camera = "eye=0,0,3.5;target=0,0,0;up=0,1,0;fov=40"
lambda_plus = 0.2
lambda_minus = 0.2
  [[image_set.region]]
  name = "left"
  roi = "sphere:-0.5,0,0.85,0.3"
  [[image_set.region]]
  name = "right"
  roi = "sphere:0.5,0,0.85,0.3"

[[filler]]
name = "f1"
mesh = "sphere.ply"
camera = "eye=2,1,2.5;target=0,0,0;up=0,1,0;fov=40"
)";

class PredictCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    persuade::filter::write_mesh(dir_ / "sphere.ply", persuade::filter::icosphere(3));
    persuade::testing::write_text(dir_ / "p.toml", kProtocol);
  }
  persuade::testing::TempDir dir_;
};

TEST_F(PredictCliTest, PredictsEveryCellWithMeshSaliencyImages) {
  const auto r = run_persuade(
      {"predict", (dir_ / "p.toml").string(), "--observers", "4", "--seed", "3", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("observers"), 4);
  EXPECT_EQ(j.at("rate_hz"), 60.0);
  // 3 methods x (2 regions + both).
  ASSERT_EQ(j.at("cells").size(), 9u);
  for (const auto& c : j.at("cells")) {
    ASSERT_TRUE(c.at("roi_percent").is_number()) << c.dump();
    EXPECT_GE(c.at("roi_percent").get<double>(), 0);
    EXPECT_LE(c.at("roi_percent").get<double>(), 100);
    EXPECT_EQ(c.at("per_observer").size(), 4u);
  }
  // 3 contrasts x (2 regions + both).
  EXPECT_EQ(j.at("contrasts").size(), 9u);
  // The mesh saliency of the visible surface beside every mesh-rendered image.
  const auto saliency =
      persuade::stimulus::read_png(dir_ / "stimuli" / "ball-persuasion-left.saliency.png", 1);
  EXPECT_EQ(saliency.width, 320);
  EXPECT_EQ(saliency.height, 256);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "stimuli" / "filler-f1.saliency.png"));
  const auto manifest =
      nlohmann::json::parse(persuade::testing::read_text(dir_ / "stimuli" / "manifest.json"));
  EXPECT_EQ(manifest.at("images").at(0).at("saliency").at("file"), "ball-original.saliency.png");

  // The same seed predicts the same; the human-readable table names the sets.
  const auto again = run_persuade(
      {"predict", (dir_ / "p.toml").string(), "--observers", "4", "--seed", "3", "--json"});
  EXPECT_EQ(nlohmann::json::parse(again.out).at("cells"), j.at("cells"));
  const auto table = run_persuade({"predict", (dir_ / "p.toml").string(), "--observers", "3"});
  ASSERT_EQ(table.exit_status, 0) << table.err;
  EXPECT_NE(table.out.find("Predicted ROI fixation share"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("persuasion - original"), std::string::npos) << table.out;
}

TEST_F(PredictCliTest, SweepBuildsOneCachedFolderPerValue) {
  const auto r = run_persuade({"predict", (dir_ / "p.toml").string(), "--observers", "3", "--sweep",
                               "lambda-plus=0.1:0.2:0.1", "--json"});
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.at("points").size(), 2u);
  EXPECT_DOUBLE_EQ(j.at("points").at(0).at("lambda_plus").get<double>(), 0.1);
  EXPECT_DOUBLE_EQ(j.at("points").at(1).at("lambda_plus").get<double>(), 0.2);
  EXPECT_TRUE(
      std::filesystem::exists(dir_ / "stimuli" / "sweep" / "lambda-plus-0.1" / "manifest.json"));
  EXPECT_TRUE(
      std::filesystem::exists(dir_ / "stimuli" / "sweep" / "lambda-plus-0.2" / "manifest.json"));
  // Fillers are not rendered for a sweep.
  EXPECT_FALSE(
      std::filesystem::exists(dir_ / "stimuli" / "sweep" / "lambda-plus-0.1" / "filler-f1.png"));
}

TEST_F(PredictCliTest, BadOptionsFailWithOneLineAndExitStatus2) {
  auto r = run_persuade({"predict", (dir_ / "p.toml").string(), "--sweep", "lambda=0.1:0.3:0.05"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err,
            "persuade: --sweep: unknown parameter 'lambda' (did you mean 'lambda-plus'?); only "
            "lambda-plus can be swept\n");
  EXPECT_EQ(r.out, "");
  r = run_persuade({"predict", (dir_ / "p.toml").string(), "--sweep", "lambda-plus=0.3:0.1:0.05"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "persuade: --sweep: FROM (0.3) must not exceed TO (0.1)\n");
  r = run_persuade({"predict", (dir_ / "p.toml").string(), "--observers", "1"});
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_EQ(r.err, "persuade: --observers: at least 2 observers are needed\n");
  EXPECT_FALSE(std::filesystem::exists(dir_ / "stimuli")) << "nothing built for bad options";
}

}  // namespace
