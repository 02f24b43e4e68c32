// predict_attention on hand-made stimuli (no GL): predicted attention
// follows the images, not their labels; a planted bias toward the ROI is
// detected with a small required n; identical images give no effect.
#include <gtest/gtest.h>

#include <cmath>

#include "observer_support.hpp"
#include "persuade/core/error.hpp"
#include "persuade/protocols/predict.hpp"
#include "test_support.hpp"

namespace persuade::protocols {
namespace {

using persuade::testing::Disc;
using persuade::testing::write_disc_image;

constexpr const char* kProtocol = R"(
[study]
name = "predict-test"
tracker = "sim:?rate=60"

[display]
resolution = [640, 512]
size_mm = [337.9, 270.3]
distance_mm = 609.6

[timing]
stimulus_ms = 5000

[stimuli]
directory = "stimuli"
size = [640, 512]

[[image_set]]
name = "discs"
generator = "golfball"
camera = "eye=0,0,4.6;target=0,0,0;up=0,1,0;fov=30"
  [[image_set.region]]
  name = "left"
  roi = "sphere:-0.45,0.2,0.87,0.25"
  [[image_set.region]]
  name = "right"
  roi = "sphere:0.45,0.2,0.87,0.25"
)";

// Two discs, left and right; `left_gray`/`right_gray` set how much each
// stands out from the 0.5 background. Masks: discs of radius 70 around them.
class PredictTest : public ::testing::Test {
 protected:
  void SetUp() override {
    persuade::testing::write_text(dir_ / "p.toml", kProtocol);
    protocol_ = load_protocol(dir_ / "p.toml");
    manifest_.directory = dir_.path();
    draw("plain.png", 0.7, 0.7);
    draw("left-strong.png", 1.0, 0.7);
    draw("right-strong.png", 0.7, 1.0);
    draw("left-mild.png", 0.8, 0.7);
    draw("right-mild.png", 0.7, 0.8);
    mask("mask-left.png", kLeftX);
    mask("mask-right.png", kRightX);
  }

  void draw(const std::string& name, double left_gray, double right_gray) {
    write_disc_image(dir_ / name, 640, 512,
                     {{kLeftX, 256, 40, left_gray},
                      {kRightX, 256, 40, right_gray},
                      {320, 120, 25, 0.2},
                      {320, 400, 25, 0.8}});
  }
  void mask(const std::string& name, double x) {
    stimulus::Image m(640, 512, 1);
    for (int v = 0; v < 512; ++v)
      for (int u = 0; u < 640; ++u)
        m.at(u, v) = std::hypot(u + 0.5 - x, v + 0.5 - 256) <= 70 ? 255 : 0;
    stimulus::write_png(dir_ / name, m);
  }

  // The manifest: image key -> file.
  StimulusManifest manifest(const std::map<std::string, std::string>& files) const {
    StimulusManifest m = manifest_;
    for (const auto& id : protocol_images(protocol_)) {
      if (id.is_filler()) continue;
      StimulusImage img;
      img.id = id;
      img.file = files.at(id.key());
      img.width = 640;
      img.height = 512;
      img.masks["left"] = {"mask-left.png", "", 0};
      img.masks["right"] = {"mask-right.png", "", 0};
      m.images.push_back(img);
    }
    return m;
  }

  static std::map<std::string, std::string> paper_like() {
    return {{"discs/original", "plain.png"},
            {"discs/gaussian-left", "left-mild.png"},
            {"discs/gaussian-right", "right-mild.png"},
            {"discs/persuasion-left", "left-strong.png"},
            {"discs/persuasion-right", "right-strong.png"}};
  }

  static constexpr double kLeftX = 170, kRightX = 470;
  persuade::testing::TempDir dir_;
  Protocol protocol_;
  StimulusManifest manifest_;
};

TEST_F(PredictTest, PredictedAttentionFollowsTheImagesNotTheLabels) {
  PredictOptions options;
  options.observers = 12;
  const auto labelled = predict_attention(protocol_, manifest(paper_like()), options);
  // Swap the labels (file names) of the two persuasion images.
  auto swapped_files = paper_like();
  std::swap(swapped_files["discs/persuasion-left"], swapped_files["discs/persuasion-right"]);
  const auto swapped = predict_attention(protocol_, manifest(swapped_files), options);

  const auto share = [](const PredictResult& r, const char* region) {
    return r.cell("discs", Method::persuasion, region)->mean_percent;
  };
  const double original_left = labelled.cell("discs", Method::original, "left")->mean_percent;
  // As labelled, the enhanced disc draws the gaze to the labelled region...
  EXPECT_GT(share(labelled, "left"), original_left + 5);
  EXPECT_GT(share(labelled, "right"),
            labelled.cell("discs", Method::original, "right")->mean_percent + 5);
  // ...with the labels swapped the "persuasion-left" image shows the right
  // disc enhanced, and the gaze goes right: the labelled region loses.
  EXPECT_LT(share(swapped, "left"), original_left);
  EXPECT_LT(share(swapped, "left"), share(labelled, "left") - 10);
  const auto* effect = swapped.contrast("discs", "", Method::persuasion, Method::original);
  ASSERT_NE(effect, nullptr);
  EXPECT_LT(effect->mean_diff, 0);
  // The originals and Gaussian images did not change: neither did their prediction.
  EXPECT_DOUBLE_EQ(swapped.cell("discs", Method::original, "left")->mean_percent, original_left);
}

TEST_F(PredictTest, AnObserverIgnoresTheFileName) {
  std::filesystem::copy_file(dir_ / "left-strong.png", dir_ / "original-label.png");
  const auto scanpath = [&](const std::string& file) {
    ObserverParams p;
    p.seed = 3;
    VirtualObserver observer(p, persuade::testing::small_display());
    observer.on_fixation_cross({320, 256}, 0);
    observer.on_stimulus(dir_ / file, {0, 0}, 900'000);
    return persuade::testing::sample_gaze(observer, 0, 6'000'000, 60);
  };
  const auto a = scanpath("left-strong.png"), b = scanpath("original-label.png");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!a.valid[i]) continue;
    EXPECT_EQ(a.x_px[i], b.x_px[i]);
    EXPECT_EQ(a.y_px[i], b.y_px[i]);
  }
}

TEST_F(PredictTest, APlantedBiasTowardTheRoiIsDetectedAndIdenticalImagesShowNone) {
  std::map<std::string, std::string> same;
  for (const auto& [key, file] : paper_like()) same[key] = "plain.png";
  PredictOptions options;
  options.observers = 18;
  const auto none = predict_attention(protocol_, manifest(same), options);
  const auto* null_effect = none.contrast("discs", "", Method::persuasion, Method::original);
  ASSERT_NE(null_effect, nullptr);
  EXPECT_LT(std::fabs(null_effect->mean_diff), 6.0);
  EXPECT_GT(null_effect->n_required, 30) << "no real effect needs a very large study";

  // Plant a bias toward the filtered region of every persuasion image.
  options.planted_bias = [this](const StimulusImage& img) {
    AttentionBias bias;
    if (img.id.method != Method::persuasion) return bias;
    const auto m = stimulus::read_png(dir_ / img.masks.at(img.id.region).file, 1);
    bias.width = m.width;
    bias.height = m.height;
    for (auto v : m.pixels) bias.values.push_back(v / 255.0f);
    bias.weight = 2.0;
    return bias;
  };
  const auto planted = predict_attention(protocol_, manifest(same), options);
  const auto* effect = planted.contrast("discs", "", Method::persuasion, Method::original);
  ASSERT_NE(effect, nullptr);
  EXPECT_GT(effect->mean_diff, 10);
  EXPECT_LT(effect->p, 0.05);
  EXPECT_LT(effect->n_required, 10);
  EXPECT_GT(effect->ci_low, 0);
}

TEST_F(PredictTest, AMissingImageNamesTheManifest) {
  auto files = paper_like();
  StimulusManifest m = manifest(files);
  m.images.pop_back();
  try {
    predict_attention(protocol_, m, {});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("image 'discs/persuasion-right' of the protocol is missing"),
        std::string::npos)
        << e.what();
  }
}

TEST(SweepSpecTest, ParsesValuesAndRejectsBadSpecsInOneLine) {
  const auto spec = parse_sweep("lambda-plus=0.1:0.3:0.05");
  const std::vector<double> expected{0.1, 0.15, 0.2, 0.25, 0.3};
  ASSERT_EQ(spec.values().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_NEAR(spec.values()[i], expected[i], 1e-12);
  const auto message = [](const char* text) {
    try {
      parse_sweep(text);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("lambda-plus"),
            "--sweep: expected PARAMETER=FROM:TO:STEP (e.g. lambda-plus=0.1:0.3:0.05), got "
            "'lambda-plus'");
  EXPECT_EQ(message("lambda=0.1:0.3:0.05"),
            "--sweep: unknown parameter 'lambda' (did you mean 'lambda-plus'?); only lambda-plus "
            "can be swept");
  EXPECT_EQ(message("lambda-plus=0.1:0.3"),
            "--sweep: expected FROM:TO:STEP after 'lambda-plus=', got '0.1:0.3'");
  EXPECT_EQ(message("lambda-plus=0.1:x:0.05"), "--sweep: TO 'x' is not a number");
  EXPECT_EQ(message("lambda-plus=0.1:0.3:0"), "--sweep: STEP must be > 0, got 0");
  EXPECT_EQ(message("lambda-plus=0.3:0.1:0.05"), "--sweep: FROM (0.3) must not exceed TO (0.1)");
  EXPECT_EQ(message("lambda-plus=0:0.3:0.05"),
            "--sweep: FROM must be > 0 (lambda-plus is a positive strength), got 0");
}

TEST(TrackerRateTest, ReadsTheRateQuery) {
  EXPECT_EQ(tracker_rate_hz("sim:"), 60);
  EXPECT_EQ(tracker_rate_hz("sim:?rate=120&noise_px=1"), 120);
  EXPECT_EQ(tracker_rate_hz("iscan:/dev/ttyUSB0?baud=115200&rate=240"), 240);
}

}  // namespace
}  // namespace persuade::protocols
