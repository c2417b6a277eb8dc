// Scene dataset files (DATASET_FORMAT.md): the committed hand-made dataset loads with the values
// written in it, a save/load round trip keeps every image, and malformed inputs give errors
// naming the file and the field.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "mantis_detection/scene_dataset.hpp"

namespace fs = std::filesystem;
using namespace mantis::detection;

namespace
{

const std::string kTiny = std::string(MANTIS_DETECTION_TEST_DATA_DIR) + "/tiny_dataset";

fs::path temp_dir(const std::string & name)
{
  const fs::path p = fs::path(MANTIS_TEST_BINARY_DIR) / ("test_scene_dataset_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void write(const fs::path & p, const std::string & text)
{
  std::ofstream f(p);
  f << text;
}

std::string error_of(const std::string & folder)
{
  try {
    load_scene_dataset(folder);
  } catch (const std::invalid_argument & e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SceneDataset, HandMadeDatasetLoads)
{
  LoadOptions lo;
  lo.scanner_depth = true;
  const SceneDataset ds = load_scene_dataset(kTiny, lo);
  ASSERT_EQ(ds.scenes.size(), 2u);
  EXPECT_EQ(ds.classes, (std::vector<std::string>{"mug", "cup"}));
  const SceneRecord & s = ds.scenes[0];
  EXPECT_EQ(s.id, 7);
  ASSERT_EQ(s.image.type(), CV_8UC3);
  EXPECT_EQ(s.image.cols, 8);
  EXPECT_EQ(s.image.rows, 6);
  // color.png holds BGR (10, 20, 30) everywhere; the loader gives RGB.
  EXPECT_EQ(s.image.at<cv::Vec3b>(2, 3), cv::Vec3b(30, 20, 10));
  ASSERT_EQ(s.depth.type(), CV_32FC1);
  // depth.png: 1250 mm everywhere except pixel (0, 0) = 0 (no depth).
  EXPECT_NEAR(s.depth.at<float>(3, 4), 1.25f, 1e-6);
  EXPECT_TRUE(std::isnan(s.depth.at<float>(0, 0)));
  EXPECT_DOUBLE_EQ(s.intrinsics.fx, 10.0);
  EXPECT_DOUBLE_EQ(s.intrinsics.cy, 2.5);
  ASSERT_EQ(s.planes.size(), 1u);
  EXPECT_TRUE(s.planes[0].is_floor);
  ASSERT_EQ(s.labels.size(), 2u);
  EXPECT_EQ(s.labels[0].class_name, "mug");
  EXPECT_DOUBLE_EQ(s.labels[0].box.w, 3.0);
  EXPECT_DOUBLE_EQ(s.labels[0].occlusion, 0.25);
  EXPECT_TRUE(s.labels[1].difficult);
  const SceneInput in = s.input();
  ASSERT_TRUE(in.floor.has_value());
  EXPECT_NEAR(in.floor->offset, 1.3, 1e-12);
  EXPECT_NEAR(in.floor->normal.y(), -1.0, 1e-12);
  // The second image is gray and has no depth file (2-D only data is accepted).
  EXPECT_EQ(ds.scenes[1].image.type(), CV_8UC1);
  EXPECT_TRUE(ds.scenes[1].depth.empty());
  EXPECT_EQ(ground_truth_of(ds.scenes).size(), 3u);
}

TEST(SceneDataset, SaveLoadRoundTrip)
{
  const fs::path dir = temp_dir("roundtrip");
  SceneRecord s;
  s.id = 3;
  s.seed = 42;
  s.image = cv::Mat(12, 16, CV_8UC3, cv::Scalar(1, 2, 3));
  s.depth = cv::Mat(12, 16, CV_32FC1, cv::Scalar(0.8765));
  s.depth.at<float>(5, 5) = std::numeric_limits<float>::quiet_NaN();
  s.scanner_depth = s.depth.clone();
  s.reflectance = cv::Mat(12, 16, CV_32FC1, cv::Scalar(37.5));
  s.normals = cv::Mat(12, 16, CV_32FC3, cv::Scalar(0.0, -0.6, -0.8));
  s.plane_labels = cv::Mat(12, 16, CV_16UC1, cv::Scalar(2));
  s.intrinsics = CameraIntrinsics{20.0, 21.0, 7.5, 5.5};
  ScenePlane p;
  p.plane.normal = Eigen::Vector3d(0.0, -0.6, -0.8);
  p.plane.offset = 0.9;
  p.horizontal = true;
  s.planes.push_back(p);
  s.labels.push_back(SceneLabel{"stapler", Box{1, 2, 5, 4}, 0.5, true, false});
  save_scene_images(dir.string(), s);
  save_scene_dataset_json(dir.string(), SceneDatasetInfo{"d", "g", "def", "cmd"}, {"stapler"}, {s});
  LoadOptions lo;
  lo.scanner_depth = lo.reflectance = lo.normals = lo.plane_labels = true;
  const SceneDataset ds = load_scene_dataset(dir.string(), lo);
  ASSERT_EQ(ds.scenes.size(), 1u);
  const SceneRecord & r = ds.scenes[0];
  EXPECT_EQ(ds.info.definition, "def");
  EXPECT_EQ(r.seed, 42u);
  EXPECT_EQ(r.image.at<cv::Vec3b>(4, 4), cv::Vec3b(1, 2, 3));
  EXPECT_NEAR(r.depth.at<float>(0, 0), 0.877f, 1e-6);  // millimetre PNG
  EXPECT_TRUE(std::isnan(r.depth.at<float>(5, 5)));
  EXPECT_NEAR(r.scanner_depth.at<float>(1, 1), 0.877f, 1e-6);
  EXPECT_NEAR(r.reflectance.at<float>(1, 1), 37.5f, 1e-6);
  EXPECT_NEAR(r.normals.at<cv::Vec3f>(2, 2)[1], -0.6f, 1e-4);
  EXPECT_EQ(r.plane_labels.at<std::uint16_t>(3, 3), 2);
  EXPECT_DOUBLE_EQ(r.intrinsics.fy, 21.0);
  ASSERT_EQ(r.labels.size(), 1u);
  EXPECT_TRUE(r.labels[0].truncated);
  EXPECT_DOUBLE_EQ(r.labels[0].occlusion, 0.5);
  EXPECT_FALSE(r.input().floor.has_value());
  EXPECT_EQ(r.input().planes.size(), 1u);
}

TEST(SceneDataset, ErrorsNameFileAndField)
{
  const fs::path dir = temp_dir("errors");
  EXPECT_NE(error_of(dir.string()).find("dataset.json"), std::string::npos);
  cv::imwrite((dir / "c.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(0, 0, 0)));
  cv::imwrite((dir / "d.png").string(), cv::Mat(5, 8, CV_16UC1, cv::Scalar(1000)));
  const std::string head = R"({"format": "mantis_detection_dataset/1", "images": [{"id": 0, "file_name": "c.png", )"
    R"("width": 8, "height": 6, )";
  const std::string k = R"("intrinsics": {"fx": 10, "fy": 10, "cx": 4, "cy": 3})";
  write(dir / "dataset.json", head + k + R"(}], "annotations": [{"image_id": 0, "class": "mug"}]})");
  std::string e = error_of(dir.string());
  EXPECT_NE(e.find("annotations[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("bbox"), std::string::npos) << e;
  write(dir / "dataset.json", head + R"("intrinsics": {"fx": 10, "cx": 4, "cy": 3}}], "annotations": []})");
  e = error_of(dir.string());
  EXPECT_NE(e.find("images[0].intrinsics"), std::string::npos) << e;
  EXPECT_NE(e.find("'fy'"), std::string::npos) << e;
  write(dir / "dataset.json", head + k + R"(, "depth_file": "d.png"}], "annotations": []})");
  e = error_of(dir.string());
  EXPECT_NE(e.find("depth_file"), std::string::npos) << e;
  EXPECT_NE(e.find("differs"), std::string::npos) << e;
  write(dir / "dataset.json", head + k + R"(, "depth_file": "missing.png"}], "annotations": []})");
  e = error_of(dir.string());
  EXPECT_NE(e.find("missing.png"), std::string::npos) << e;
  write(dir / "dataset.json", head + k + R"(}], "annotations": [{"image_id": 5, "class": "mug", "bbox": [0, 0, 1, 1]}]})");
  e = error_of(dir.string());
  EXPECT_NE(e.find("image_id 5"), std::string::npos) << e;
  write(dir / "dataset.json", R"({"format": "other/2", "images": [], "annotations": []})");
  e = error_of(dir.string());
  EXPECT_NE(e.find("'format'"), std::string::npos) << e;
}
