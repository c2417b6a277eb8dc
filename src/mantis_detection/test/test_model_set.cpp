// ModelSet on synthetic "mug versus picture of a mug" scenes: training every detector, the model
// directory round trip (same detections after save / load), calibrated probabilities in [0, 1],
// 3-D beating 2-D where only depth tells objects from pictures, and model-file errors naming the
// file and field. Also the logistic model's YAML round trip, aspect clustering of training boxes,
// merging of aspect sub-models' detections, a class with two aspect groups getting two
// sub-models, format-1 (single-model) files still loading, combined rescoring patch_3d's
// detections, and the return features (where the scanner got no laser return) of scenes that have
// a scanner depth.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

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
  // These scenes are easy: a soft cascade drops every background window, and the calibrations
  // would have no false detection to learn from.
  p.cascade_stumps.clear();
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

/// Writes `content` as `file` of the model directory `dir`, then expects ModelSet::load to refuse
/// the directory with an error naming `field` and the file (`why`: the failure message otherwise).
void expect_load_refused(const fs::path & dir, const std::string & file, const YAML::Node & content,
  const std::string & field, const std::string & why)
{
  std::ofstream((dir / file).string()) << YAML::Dump(content) << "\n";
  try {
    ModelSet::load(dir.string());
    ADD_FAILURE() << why;
  } catch (const ModelFileError & e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
  }
}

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
  EXPECT_THROW(models_->detect((*test_)[0].input(), "patch_2d", 1.5), std::invalid_argument);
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
  // The sub-models keep the training's border overhang (windows over the image's sides).
  std::ifstream f(dir / "mug_patch_3d.yaml");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("border_overhang: 0.5"), std::string::npos);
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

TEST_F(ModelSetTest, CombinedRescoresPatch3dDetections)
{
  // Default training: combined's candidates are patch_3d's sub-models' detections taken with a
  // looser NMS (0.6, up to 150), rescored (inputs: patch_3d score and 3-D features, squared too),
  // then NMS'd as patch_3d's are.
  const fs::path dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_comb3d";
  fs::remove_all(dir);
  models_->save(dir.string());
  const YAML::Node n = YAML::LoadFile((dir / "mug_combined.yaml").string());
  EXPECT_EQ(n["candidates"]["nms_iou"].as<double>(), 0.6);
  EXPECT_EQ(n["candidates"]["max_candidates"].as<int>(), 150);
  // A file without them (older files) rescores patch_3d's own detections: exactly its windows.
  YAML::Node own = YAML::Clone(n);
  own["candidates"].remove("nms_iou");
  own["candidates"].remove("max_candidates");
  std::ofstream((dir / "mug_combined.yaml").string()) << YAML::Dump(own) << "\n";
  const ModelSet own_models = ModelSet::load(dir.string());
  for (int k = 0; k < 3; ++k) {
    const auto p3 = models_->detect((*test_)[k].input(), "patch_3d");
    const auto comb = own_models.detect((*test_)[k].input(), "combined");
    ASSERT_EQ(comb.size(), p3.size());
    auto among_p3 = [&](const ClassDetection & c) {
        return std::any_of(p3.begin(), p3.end(), [&](const auto & d) {return iou(d.box, c.box) > 0.999;});
      };
    for (const auto & c : comb) {
      EXPECT_TRUE(among_p3(c)) << "combined window not among patch_3d's";
    }
    const auto loose = models_->detect((*test_)[k].input(), "combined");
    EXPECT_LE(loose.size(), 50u);
    for (std::size_t i = 0; i < loose.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        EXPECT_LE(iou(loose[i].box, loose[j].box), 0.3) << "combined's detections not NMS'd";
      }
    }
  }
  // The file's max_candidates holds: one candidate per sub-model and scene, one detection.
  YAML::Node one = YAML::Clone(n);
  one["candidates"]["max_candidates"] = 1;
  std::ofstream((dir / "mug_combined.yaml").string()) << YAML::Dump(one) << "\n";
  const ModelSet one_model = ModelSet::load(dir.string());
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(models_->detect((*test_)[k].input(), "patch_3d").size(), 1u);
    EXPECT_EQ(one_model.detect((*test_)[k].input(), "combined").size(), 1u);
  }
  EXPECT_EQ(n["candidates"]["detector"].as<std::string>(), "patch_3d");
  EXPECT_FALSE(n["uses_patch_3d"].as<bool>());
  EXPECT_EQ(n["logistic"]["mean"].size(), 14u);
  EXPECT_EQ(n["logistic"]["weights"].size(), 14u + 13u);
  EXPECT_EQ(YAML::LoadFile((dir / "mug_features_3d.yaml").string())["candidates"]["detector"].as<std::string>(),
    "patch_2d");
  // An unknown candidate source is refused, naming the file and field.
  YAML::Node bad = YAML::Clone(n);
  bad["candidates"]["detector"] = "patch_9";
  expect_load_refused(dir, "mug_combined.yaml", bad, "candidates.detector",
    "candidates.detector patch_9 must be refused");
  bad = YAML::Clone(n);
  bad["candidates"].remove("max_candidates");
  expect_load_refused(dir, "mug_combined.yaml", bad, "max_candidates", "nms_iou without max_candidates loaded");
  bad = YAML::Clone(n);
  bad["candidates"]["nms_iou"] = 1.5;
  expect_load_refused(dir, "mug_combined.yaml", bad, "candidates.nms_iou", "nms_iou 1.5 loaded");
  ModelTrainingParams p = small_params();
  p.combined_candidates = "patch_4d";
  EXPECT_THROW(ModelSet::train(*train_, p), std::invalid_argument);
  p = small_params();
  p.combined_candidate_nms = 1.0;
  EXPECT_THROW(ModelSet::train(*train_, p), std::invalid_argument);
  p = small_params();
  p.box_vote_scale = -1.0;
  EXPECT_THROW(ModelSet::train(*train_, p), std::invalid_argument);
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

TEST(AspectClusters, TwoGroupsGiveTwoClusters)
{
  std::vector<double> a;
  for (int i = 0; i < 20; ++i) {
    a.push_back(0.5 + 0.01 * (i % 5));   // wide boxes
    a.push_back(1.8 + 0.02 * (i % 5));   // tall boxes
  }
  AspectClusteringParams p;
  p.max_clusters = 3;
  p.min_cluster_size = 5;
  const AspectClusters c = cluster_aspects(a, p);
  ASSERT_EQ(c.centres.size(), 2u);
  EXPECT_NEAR(c.centres[0], 0.52, 0.02);
  EXPECT_NEAR(c.centres[1], 1.84, 0.03);
  ASSERT_EQ(c.assignment.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(c.assignment[i], a[i] < 1.0 ? 0 : 1) << a[i];
  }
}

TEST(AspectClusters, TightAspectsKeepOneAndLimitsHold)
{
  std::vector<double> tight;
  for (int i = 0; i < 40; ++i) {
    tight.push_back(1.0 + 0.01 * (i % 20));  // p90 / p10 < max_spread (1.25)
  }
  AspectClusteringParams p;
  EXPECT_EQ(cluster_aspects(tight, p).centres.size(), 1u);
  std::vector<double> spread;
  for (int i = 0; i < 60; ++i) {
    spread.push_back(std::exp(-0.7 + 1.4 * i / 59.0));  // 0.5 .. 2.0, spread 4 -> three groups
  }
  EXPECT_EQ(cluster_aspects(spread, p).centres.size(), 3u);
  p.max_clusters = 1;
  EXPECT_EQ(cluster_aspects(spread, p).centres.size(), 1u);
  p.max_clusters = 3;
  p.min_cluster_size = 25;  // 60 boxes cannot fill three groups of 25
  const AspectClusters two = cluster_aspects(spread, p);
  ASSERT_EQ(two.centres.size(), 2u);
  EXPECT_LT(two.centres[0], 1.0);
  EXPECT_GT(two.centres[1], 1.0);
  EXPECT_THROW(cluster_aspects({}, AspectClusteringParams{}), std::invalid_argument);
  EXPECT_THROW(cluster_aspects({1.0, -1.0}, AspectClusteringParams{}), std::invalid_argument);
  p.max_clusters = 0;
  EXPECT_THROW(cluster_aspects(spread, p), std::invalid_argument);
}

TEST(CrossClass, OneObjectKeepsItsMostProbableClass)
{
  const Box obj{100, 100, 40, 50};
  const Box near{104, 102, 40, 50};   // IoU with obj ~0.77
  const Box apart{300, 100, 40, 50};
  const std::vector<ClassDetection> in{
    {"mug", obj, 0.9, 2.2}, {"mug", apart, 0.3, -0.8}, {"mug", near, 0.4, -0.4},
    {"cup", near, 0.6, 0.4}, {"cup", apart, 0.7, 0.8}, {"stapler", obj, 0.9, 2.2}};
  const auto out = suppress_across_classes(in, 0.5);
  // Most probable first: stapler@obj ties with the earlier mug@obj and goes, cup@apart (0.7)
  // stays, cup@near (0.6) loses to mug@obj (IoU 0.76), mug@near (0.4) stays (its rivals are gone
  // and mug@obj is its own class: same-class overlaps are the detectors' own NMS), mug@apart loses
  // to cup@apart.
  std::vector<std::string> kept;
  for (const auto & d : out) {
    kept.push_back(d.class_name + (d.box.x == 300 ? "@apart" : d.box.x == 104 ? "@near" : "@obj"));
  }
  EXPECT_EQ(kept, (std::vector<std::string>{"mug@obj", "mug@near", "cup@apart"}));
  EXPECT_EQ(suppress_across_classes(in, 1.0).size(), in.size());
  // Only identical boxes compete: stapler@obj, mug@near and mug@apart go.
  EXPECT_EQ(suppress_across_classes(in, 0.9).size(), 3u);
}

TEST(MergeDetections, OverlappingSubModelDetectionsMergeIntoOne)
{
  // Sub-model A (wide window) and sub-model B (square window) both fire on one object; B also
  // fires elsewhere. One NMS keeps the better of the overlapping pair and the separate one.
  const ClassDetection a{"stapler", Box{100, 100, 60, 30}, 0.7, 0.85};
  const ClassDetection b{"stapler", Box{104, 96, 50, 42}, 0.6, 0.41};
  const ClassDetection c{"stapler", Box{300, 200, 40, 40}, 0.55, 0.2};
  ASSERT_GT(iou(a.box, b.box), 0.3);
  const auto merged = merge_detections({b, c, a}, 0.3, 10);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_DOUBLE_EQ(merged[0].score, a.score);
  EXPECT_DOUBLE_EQ(merged[0].box.w, 60.0);
  EXPECT_DOUBLE_EQ(merged[1].score, c.score);
  EXPECT_EQ(merge_detections({b, c, a}, 0.3, 1).size(), 1u);
  EXPECT_EQ(merge_detections({b, a}, 0.9, 10).size(), 2u);  // below the IoU threshold: both kept
  EXPECT_THROW(merge_detections({a}, 1.0, 10), std::invalid_argument);
}

namespace
{

int sub_models_in(const fs::path & file)
{
  return static_cast<int>(YAML::LoadFile(file.string())["sub_models"].size());
}

}  // namespace

TEST_F(ModelSetTest, TwoAspectGroupsGetTwoSubModels)
{
  // The plain mug scenes have one aspect group. Relabel half the mugs with a box twice as wide
  // (centred on the mug), giving a wide and a square group: two sub-models per patch detector.
  const fs::path one_dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_one_group";
  const fs::path two_dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_two_groups";
  fs::remove_all(one_dir);
  fs::remove_all(two_dir);
  models_->save(one_dir.string());
  EXPECT_EQ(sub_models_in(one_dir / "mug_patch_2d.yaml"), 1);
  std::vector<SceneRecord> mixed = *train_;
  int k = 0;
  for (auto & s : mixed) {
    for (auto & l : s.labels) {
      if (k++ % 2 == 1) {
        l.box = Box{l.box.x - l.box.w / 2.0, l.box.y, 2.0 * l.box.w, l.box.h};
      }
    }
  }
  ModelTrainingParams p = small_params();
  p.aspect_clusters.min_cluster_size = 4;
  std::vector<ClassTrainingLog> log;
  const ModelSet two = ModelSet::train(mixed, p, &log);
  ASSERT_EQ(log.size(), 1u);
  ASSERT_EQ(log[0].sub_model_aspects.size(), 2u);
  EXPECT_LT(log[0].sub_model_aspects[0], 0.75 * log[0].sub_model_aspects[1]);
  two.save(two_dir.string());
  EXPECT_EQ(sub_models_in(two_dir / "mug_patch_2d.yaml"), 2);
  EXPECT_EQ(sub_models_in(two_dir / "mug_patch_3d.yaml"), 2);
  const ModelSet loaded = ModelSet::load(two_dir.string());
  const auto a = two.detect((*test_)[0].input(), "patch_3d");
  const auto b = loaded.detect((*test_)[0].input(), "patch_3d");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  // Merged: no two kept detections overlap above the NMS threshold, best first.
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].score, b[i].score, 1e-6);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_LE(iou(a[i].box, a[j].box), 0.3 + 1e-9);
      EXPECT_GE(a[j].score, a[i].score);
    }
  }
}

TEST_F(ModelSetTest, FormatOneFilesStillLoad)
{
  // Rewrite a saved model directory into format 1 (one patch detector per file at top level, raw
  // boosted scores): it loads, and patch_2d gives the same boxes and probabilities with the raw
  // scores the sub-model's calibration maps to those probabilities.
  const fs::path dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_format1";
  fs::remove_all(dir);
  ModelTrainingParams p = small_params();
  // Format 1 knew combined = [patch_2d score, 3-D features] on patch_2d candidates only.
  p.combined_candidates = "patch_2d";
  p.combined_uses_patch_3d = false;
  p.squared_3d_features = false;
  const ModelSet current = ModelSet::train(*train_, p);
  current.save(dir.string());
  YAML::Node man = YAML::LoadFile((dir / "manifest.yaml").string());
  man["format"] = "mantis_detection_models/1";
  std::ofstream((dir / "manifest.yaml").string()) << YAML::Dump(man) << "\n";
  for (const auto & d : ModelSet::detector_names()) {
    const fs::path f = dir / ("mug_" + d + ".yaml");
    YAML::Node n = YAML::LoadFile(f.string());
    YAML::Node v1;
    v1["format"] = "mantis_detection_class_model/1";
    v1["class"] = "mug";
    v1["detector"] = d;
    if (n["sub_models"]) {
      ASSERT_EQ(n["sub_models"].size(), 1u);
      v1["calibration"] = n["sub_models"][0]["calibration"];
      v1["patch_detector"] = n["sub_models"][0]["patch_detector"];
    } else {
      YAML::Node c;
      c["detector"] = "patch_2d";
      c["per_image"] = n["candidates"]["per_image"];
      v1["candidates"] = c;
      v1["features"] = n["features"];
      v1["logistic"] = n["logistic"];
    }
    std::ofstream(f.string()) << YAML::Dump(v1) << "\n";
  }
  const ModelSet old = ModelSet::load(dir.string());
  for (const auto & d : ModelSet::detector_names()) {
    EXPECT_TRUE(old.has(d)) << d;
    EXPECT_NO_THROW(old.detect((*test_)[2].input(), d)) << d;
  }
  auto by_position = [](std::vector<ClassDetection> v) {
      std::sort(v.begin(), v.end(), [](const auto & u, const auto & w) {
          return std::tie(u.box.x, u.box.y, u.box.w) < std::tie(w.box.x, w.box.y, w.box.w);
        });
      return v;
    };
  // Same windows; the order may differ (format 2 ranks by calibrated log-odds).
  const auto a = by_position(current.detect((*test_)[2].input(), "patch_2d"));
  const auto b = by_position(old.detect((*test_)[2].input(), "patch_2d"));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 2u);
  bool raw_differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].box.x, b[i].box.x, 1e-9);
    EXPECT_NEAR(a[i].probability, b[i].probability, 1e-9);
    raw_differs = raw_differs || std::abs(a[i].score - b[i].score) > 1e-6;
  }
  EXPECT_TRUE(raw_differs) << "format 1 reports raw boosted scores, format 2 calibrated log-odds";
  // A raw-score file with two sub-models is refused, naming the field.
  const fs::path bad = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_bad_raw";
  fs::remove_all(bad);
  models_->save(bad.string());
  YAML::Node n = YAML::LoadFile((bad / "mug_patch_2d.yaml").string());
  n["sub_models"].push_back(YAML::Clone(n["sub_models"][0]));
  n["score"] = "raw_boosted";
  expect_load_refused(bad, "mug_patch_2d.yaml", n, "'score'", "raw scores with two sub-models must be refused");
}

TEST_F(ModelSetTest, NegativeOverlapReachesTheSubModels)
{
  // By default windows overlapping a positive by IoU 0.3 .. 0.45 are negatives too; at 0.3 they
  // are not: a different detector. (The class's labels are also the boxes no negative may overlap
  // by more than 0.3 unless they are the sub-model's own positives; a knob that never reached the
  // sample selection would leave the detections as they are.)
  ModelTrainingParams p = small_params();
  ASSERT_EQ(p.negative_max_iou, 0.45);
  p.negative_max_iou = 0.3;
  const ModelSet loose = ModelSet::train(*train_, p);
  const auto a = models_->detect((*test_)[1].input(), "patch_3d");
  const auto b = loose.detect((*test_)[1].input(), "patch_3d");
  bool differ = a.size() != b.size();
  for (std::size_t i = 0; !differ && i < a.size(); ++i) {
    differ = a[i].score != b[i].score;
  }
  EXPECT_TRUE(differ);
  p.negative_max_iou = 0.5;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

namespace
{

/// The scenes with a scanner depth: their depth, with no laser return on the mugs (dark mugs;
/// the fused depth still shows them).
std::vector<SceneRecord> with_dark_mugs(std::vector<SceneRecord> v)
{
  for (auto & s : v) {
    s.scanner_depth = s.depth.clone();
    for (const auto & l : s.labels) {
      const cv::Rect r = cv::Rect(cvRound(l.box.x), cvRound(l.box.y), cvRound(l.box.w), cvRound(l.box.h)) &
        cv::Rect(0, 0, s.depth.cols, s.depth.rows);
      s.scanner_depth(r).setTo(std::numeric_limits<float>::quiet_NaN());
    }
  }
  return v;
}

}  // namespace

TEST_F(ModelSetTest, ReturnFeaturesNeedTheScannerDepth)
{
  // The fixture's scenes have no scanner depth: its models go without the return features.
  EXPECT_FALSE(models_->needs_scanner_depth("features_3d"));
  EXPECT_FALSE(models_->needs_scanner_depth("combined"));
  const auto train = with_dark_mugs(*train_);
  const auto test = with_dark_mugs(*test_);
  std::vector<std::string> dark_stages;
  ModelTrainingParams with_channel = small_params();
  with_channel.no_return_channel = true;
  const ModelSet dark = ModelSet::train(train, with_channel, nullptr,
    [&](const std::string & stage) {dark_stages.push_back(stage);});
  EXPECT_TRUE(std::any_of(dark_stages.begin(), dark_stages.end(), [](const std::string & s) {
      return s.find("boxes from the no-return regions") != std::string::npos;
    }));
  EXPECT_TRUE(dark.needs_scanner_depth("features_3d"));
  EXPECT_TRUE(dark.needs_scanner_depth("combined"));
  EXPECT_TRUE(dark.needs_scanner_depth("patch_3d"));  // its dictionaries' no-return channel
  EXPECT_FALSE(dark.needs_scanner_depth("patch_2d"));
  const auto said = [](const std::vector<std::string> & stages, const std::string & what) {
      return std::any_of(stages.begin(), stages.end(), [&](const std::string & s) {
          return s.find(what) != std::string::npos;
        });
    };
  EXPECT_TRUE(said(dark_stages, "mug: patch_3d no-return channel on (median 1.00"));
  // Mugs the laser sees: their no-return mask is shadows at most, and the channel stays off.
  auto seen_train = train;
  for (auto & s : seen_train) {
    s.scanner_depth = s.depth.clone();
  }
  std::vector<std::string> seen_stages;
  const ModelSet seen = ModelSet::train(seen_train, with_channel, nullptr,
    [&](const std::string & stage) {seen_stages.push_back(stage);});
  EXPECT_TRUE(said(seen_stages, "mug: patch_3d no-return channel off"));
  EXPECT_FALSE(seen.needs_scanner_depth("patch_3d"));
  EXPECT_TRUE(seen.needs_scanner_depth("combined"));  // the return features

  // One training scene without its scanner depth turns them off, and the training says so.
  auto one_missing = train;
  one_missing[3].scanner_depth = cv::Mat();
  std::vector<std::string> stages;
  const ModelSet plain = ModelSet::train(one_missing, with_channel, nullptr,
    [&](const std::string & stage) {stages.push_back(stage);});
  EXPECT_FALSE(plain.needs_scanner_depth("combined"));
  EXPECT_FALSE(plain.needs_scanner_depth("patch_3d"));
  EXPECT_TRUE(std::any_of(stages.begin(), stages.end(), [](const std::string & s) {
      return s.find("return features off, no-return channel off") != std::string::npos;
    }));
  // No return exactly on the mugs: the 3-D features alone tell them better with it (nearly every
  // mug first).
  const auto gt = ground_truth_of(test);
  const auto ap = [&](const ModelSet & m) {
      return evaluate_class(detect_scenes(m, test, "features_3d"), gt, "mug").average_precision;
    };
  const double with_returns = ap(dark);
  const double without = ap(plain);
  std::printf("features_3d AP on dark mugs: %.3f with the return features, %.3f without\n", with_returns, without);
  EXPECT_GT(with_returns, 0.98);
  EXPECT_GT(with_returns, without + 0.03);

  // A scene without the scanner depth is refused by the detectors that read it, naming it.
  SceneInput in = test[0].input();
  EXPECT_NO_THROW(dark.detect(in, "combined"));
  in.scanner_depth = cv::Mat();
  try {
    dark.detect(in, "combined");
    ADD_FAILURE() << "combined with the return features needs the scanner depth";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("scanner_depth"), std::string::npos) << e.what();
  }
  EXPECT_THROW(dark.detect(in, "patch_3d"), std::invalid_argument);
  EXPECT_NO_THROW(dark.detect(in, "patch_2d"));
  EXPECT_NO_THROW(plain.detect(in, "combined"));

  // The model files say so and load back with the same detections.
  const fs::path dir = fs::path(MANTIS_TEST_BINARY_DIR) / "test_model_set_returns";
  fs::remove_all(dir);
  dark.save(dir.string());
  std::ifstream f(dir / "mug_combined.yaml");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("return_features: true"), std::string::npos);
  const ModelSet loaded = ModelSet::load(dir.string());
  EXPECT_TRUE(loaded.needs_scanner_depth("features_3d"));
  const auto a = dark.detect(test[1].input(), "combined");
  const auto b = loaded.detect(test[1].input(), "combined");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i].score, b[i].score, 1e-6);
  }
  // A malformed flag, or one that does not match the logistic's inputs, is refused naming the field.
  YAML::Node n = YAML::LoadFile((dir / "mug_combined.yaml").string());
  n["return_features"] = "sometimes";
  expect_load_refused(dir, "mug_combined.yaml", n, "'return_features'", "a non-boolean flag must be refused");
  n["return_features"] = false;
  expect_load_refused(dir, "mug_combined.yaml", n, "'logistic.mean'", "inputs without the return features");
  n["boxes_from_returns"] = true;
  expect_load_refused(dir, "mug_combined.yaml", n, "'boxes_from_returns'", "box refinement without the returns");

  // With boxes_from_returns, combined reports each box moved towards its no-return region
  // (refine_box_from_returns), with the scores of the boxes as detected.
  n["return_features"] = true;
  n["boxes_from_returns"] = false;
  std::ofstream((dir / "mug_combined.yaml").string()) << YAML::Dump(n) << "\n";
  const auto as_detected = ModelSet::load(dir.string()).detect(test[1].input(), "combined");
  n["boxes_from_returns"] = true;
  std::ofstream((dir / "mug_combined.yaml").string()) << YAML::Dump(n) << "\n";
  const auto moved = ModelSet::load(dir.string()).detect(test[1].input(), "combined");
  ASSERT_FALSE(moved.empty());
  EXPECT_LE(moved.size(), as_detected.size());
  int changed = 0;
  for (const auto & d : moved) {
    const auto same = std::find_if(as_detected.begin(), as_detected.end(), [&](const ClassDetection & e) {
        return e.score == d.score;
      });
    ASSERT_NE(same, as_detected.end());
    const Box r = refine_box_from_returns(test[1].scanner_depth, same->box);
    EXPECT_DOUBLE_EQ(d.box.x, r.x);
    EXPECT_DOUBLE_EQ(d.box.w, r.w);
    changed += d.box.x != same->box.x || d.box.w != same->box.w;
  }
  EXPECT_GT(changed, 0);
}
