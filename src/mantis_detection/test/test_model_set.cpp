// ModelSet on synthetic "mug versus picture of a mug" scenes: training every detector, the model
// directory round trip (same detections after save / load), calibrated probabilities in [0, 1],
// 3-D beating 2-D where only depth tells objects from pictures, and model-file errors naming the
// file and field. Also the logistic model's YAML round trip.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "mantis_detection/model_set.hpp"
#include "mantis_detection/scene_dataset.hpp"
#include "mantis_detection/synthetic.hpp"

namespace fs = std::filesystem;
using namespace mantis::detection;

namespace
{

std::vector<SceneRecord> scenes(int n, std::uint64_t seed0, int first_id)
{
  std::vector<SceneRecord> out;
  for (int i = 0; i < n; ++i) {
    SyntheticSceneParams p;
    p.seed = seed0 + static_cast<std::uint64_t>(i);
    p.num_cans = 1;
    const SyntheticScene s = render_mug_scene(p);
    SceneRecord r;
    r.id = first_id + i;
    r.image = s.image;
    r.depth = s.depth;
    r.intrinsics = CameraIntrinsics{s.fx, s.fy, p.size.width / 2.0, p.size.height / 2.0};
    for (const auto & b : s.mugs) {
      r.labels.push_back(SceneLabel{"mug", b, 0.0, false, false});
    }
    out.push_back(std::move(r));
  }
  return out;
}

ModelTrainingParams small_params()
{
  ModelTrainingParams p;
  p.classes = {"mug"};
  p.seed = 5;
  p.num_patches = 40;
  p.boost_rounds = 40;
  p.negatives_per_image = 15;
  p.hard_negatives_per_image = 5;
  p.candidates_per_image = 20;
  return p;
}

class ModelSetTest : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    train_ = new std::vector<SceneRecord>(scenes(16, 100, 0));
    test_ = new std::vector<SceneRecord>(scenes(10, 500, 100));
    models_ = new ModelSet(ModelSet::train(*train_, small_params()));
  }
  static void TearDownTestSuite()
  {
    delete models_;
    delete train_;
    delete test_;
  }
  static std::vector<SceneRecord> * train_;
  static std::vector<SceneRecord> * test_;
  static ModelSet * models_;
};

std::vector<SceneRecord> * ModelSetTest::train_ = nullptr;
std::vector<SceneRecord> * ModelSetTest::test_ = nullptr;
ModelSet * ModelSetTest::models_ = nullptr;

}  // namespace

TEST_F(ModelSetTest, TrainsEveryDetectorWithProbabilities)
{
  EXPECT_EQ(models_->classes(), std::vector<std::string>{"mug"});
  for (const auto & d : ModelSet::detector_names()) {
    EXPECT_TRUE(models_->has(d)) << d;
    const auto dets = models_->detect((*test_)[0].input(), d);
    ASSERT_FALSE(dets.empty()) << d;
    for (std::size_t i = 0; i < dets.size(); ++i) {
      EXPECT_EQ(dets[i].class_name, "mug");
      EXPECT_GE(dets[i].probability, 0.0);
      EXPECT_LE(dets[i].probability, 1.0);
      if (i > 0) {
        EXPECT_LE(dets[i].score, dets[i - 1].score) << d << ": best first";
      }
    }
  }
  EXPECT_FALSE(models_->has("cascade_depth"));
  EXPECT_THROW(models_->detect((*test_)[0].input(), "cascade_depth"), std::invalid_argument);
  SceneInput no_depth = (*test_)[0].input();
  no_depth.depth = cv::Mat();
  EXPECT_THROW(models_->detect(no_depth, "patch_3d"), std::invalid_argument);
  EXPECT_NO_THROW(models_->detect(no_depth, "patch_2d"));
}

TEST_F(ModelSetTest, DepthBeatsImageOnlyOnPictures)
{
  const auto gt = ground_truth_of(*test_);
  const auto ap = [&](const std::string & d) {
      return evaluate_class(detect_scenes(*models_, *test_, d), gt, "mug").average_precision;
    };
  const double ap2 = ap("patch_2d");
  const double ap3 = ap("patch_3d");
  const double apc = ap("combined");
  // Pictures of mugs look like mugs; only depth rejects them.
  EXPECT_GT(ap3, 0.8);
  EXPECT_GT(apc, 0.8);
  EXPECT_GT(ap3, ap2 + 0.05);
}

TEST_F(ModelSetTest, SaveLoadGivesSameDetections)
{
  const fs::path dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_models";
  fs::remove_all(dir);
  ModelSet copy = ModelSet::train(*train_, small_params());
  copy.manifest().command = "test";
  copy.manifest().figures.push_back(ManifestFigure{"mug", "combined", 0.5, 0.6});
  copy.save(dir.string());
  const ModelSet loaded = ModelSet::load(dir.string());
  EXPECT_EQ(loaded.manifest().command, "test");
  ASSERT_EQ(loaded.manifest().figures.size(), 1u);
  EXPECT_DOUBLE_EQ(loaded.manifest().figures[0].max_f1, 0.6);
  for (const auto & d : ModelSet::detector_names()) {
    const auto a = models_->detect((*test_)[1].input(), d);
    const auto b = loaded.detect((*test_)[1].input(), d);
    ASSERT_EQ(a.size(), b.size()) << d;
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_NEAR(a[i].score, b[i].score, 1e-6) << d;
      EXPECT_NEAR(a[i].box.x, b[i].box.x, 1e-9) << d;
      EXPECT_NEAR(a[i].probability, b[i].probability, 1e-6) << d;
    }
  }
}

TEST(ModelSetFiles, ErrorsNameFileAndField)
{
  const fs::path dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto message = [&]() -> std::string {
      try {
        ModelSet::load(dir.string());
      } catch (const ModelFileError & e) {
        return e.what();
      }
      return "";
    };
  EXPECT_NE(message().find("manifest.yaml"), std::string::npos);
  std::ofstream(dir / "manifest.yaml") << "format: mantis_detection_models/1\nclasses: [mug]\n";
  std::string m = message();
  EXPECT_NE(m.find("'models'"), std::string::npos) << m;
  std::ofstream(dir / "manifest.yaml") <<
    "format: mantis_detection_models/1\nclasses: [mug]\nmodels: {mug: {patch_2d: mug_patch_2d.yaml}}\n";
  m = message();
  EXPECT_NE(m.find("mug_patch_2d.yaml"), std::string::npos) << m;
  std::ofstream(dir / "mug_patch_2d.yaml") <<
    "format: mantis_detection_class_model/1\nclass: mug\ndetector: patch_2d\n";
  m = message();
  EXPECT_NE(m.find("mug_patch_2d.yaml"), std::string::npos) << m;
  EXPECT_NE(m.find("patch_detector"), std::string::npos) << m;
}

TEST(LogisticYaml, RoundTrip)
{
  Eigen::MatrixXd x(6, 2);
  x << 0, 1, 1, 0, 2, 2, 3, 1, 4, 5, 5, 3;
  LogisticRegression lr;
  lr.fit(x, {0, 0, 0, 1, 1, 1});
  const LogisticRegression back = LogisticRegression::from_yaml(lr.to_yaml());
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(back.decision(x.row(i).transpose()), lr.decision(x.row(i).transpose()), 1e-12);
  }
  EXPECT_THROW(LogisticRegression::from_yaml("format: mantis_logistic/1\nmean: [0]\nscale: [1]\n"),
    std::invalid_argument);
}
