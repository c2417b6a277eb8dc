#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "mantis_detection/dataset_io.hpp"

using namespace mantis::detection;

namespace
{
std::string write(const std::string & name, const std::string & text)
{
  const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}
}  // namespace

TEST(DatasetIo, GroundTruthAndDetectionsEvaluate)
{
  const auto gt_path = write("gt.json", R"({"images": [{"id": 0}, {"id": 1}],
    "annotations": [
      {"image_id": 0, "class": "mug", "bbox": [0, 0, 10, 10], "occlusion": 0.1},
      {"image_id": 1, "class": "mug", "bbox": [5, 5, 10, 10], "occlusion": 0.9}]})");
  const std::vector<Detection> dets = {{0, "mug", {1, 0, 10, 10}, 0.9}, {1, "mug", {5, 5, 10, 10}, 0.8}};
  const auto det_path = write("dets.json", detections_to_json(dets));
  const auto back = load_detections(det_path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_DOUBLE_EQ(back[0].box.x, 1.0);
  EXPECT_DOUBLE_EQ(back[1].score, 0.8);
  EXPECT_EQ(back[1].class_name, "mug");

  const auto all = load_ground_truth(gt_path);
  ASSERT_EQ(all.annotations.size(), 2u);
  EXPECT_EQ(all.image_ids.size(), 2u);
  EXPECT_DOUBLE_EQ(evaluate(back, all.annotations).at("mug").average_precision, 1.0);
  // With occlusion above 0.5 ignored, the second box is difficult: still AP 1, one GT.
  const auto visible = load_ground_truth(gt_path, 0.5);
  EXPECT_TRUE(visible.annotations[1].difficult);
  EXPECT_EQ(evaluate(back, visible.annotations).at("mug").num_ground_truth, 1);

  const auto json = evaluation_to_json(evaluate(back, all.annotations), "patch3d");
  const YAML::Node n = YAML::Load(json);
  EXPECT_DOUBLE_EQ(n["classes"]["mug"]["patch3d"]["ap"].as<double>(), 1.0);
  EXPECT_DOUBLE_EQ(n["classes"]["mug"]["patch3d"]["max_f1"].as<double>(), 1.0);
}

TEST(DatasetIo, ErrorsNameFileEntryAndField)
{
  const auto p = write("bad_gt.json", R"({"annotations": [{"image_id": 0, "class": "mug", "bbox": [0, 0, 10]}]})");
  try {
    load_ground_truth(p);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument & e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad_gt.json"), std::string::npos) << m;
    EXPECT_NE(m.find("annotations[0]"), std::string::npos) << m;
    EXPECT_NE(m.find("bbox"), std::string::npos) << m;
  }
  const auto d = write("bad_det.json", R"([{"image_id": 0, "class": "mug", "bbox": [0, 0, 1, 1]}])");
  EXPECT_THROW(load_detections(d), std::invalid_argument);
  const auto u = write("unknown_image.json",
    R"({"images": [{"id": 3}], "annotations": [{"image_id": 0, "class": "mug", "bbox": [0, 0, 1, 1]}]})");
  EXPECT_THROW(load_ground_truth(u), std::invalid_argument);
  EXPECT_THROW(load_ground_truth(std::string(MANTIS_TEST_BINARY_DIR) + "/does_not_exist.json"),
    std::invalid_argument);
}
