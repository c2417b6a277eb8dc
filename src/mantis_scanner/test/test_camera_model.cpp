#include <mantis_scanner/camera_model.hpp>

#include <gtest/gtest.h>

#include <fstream>
#include <string>

using namespace mantis_scanner;

namespace
{
CameraInfo distorted()
{
  CameraInfo c = CameraInfo::pinhole(640, 480, 620.26, 618.60, 322.95, 239.42);
  c.distortion = {0.11, -0.19, -0.0011, -0.0022, -0.034};
  c.camera_name = "webcam";
  return c;
}

std::string write(const std::string & name, const std::string & text)
{
  const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char * kValid =
  "image_width: 640\nimage_height: 480\ncamera_name: cam\n"
  "camera_matrix:\n  rows: 3\n  cols: 3\n  data: [600, 0, 320, 0, 600, 240, 0, 0, 1]\n"
  "distortion_model: plumb_bob\n"
  "distortion_coefficients:\n  rows: 1\n  cols: 5\n  data: [0.1, -0.2, 0, 0, 0]\n"
  "rectification_matrix:\n  rows: 3\n  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
  "projection_matrix:\n  rows: 3\n  cols: 4\n  data: [600, 0, 320, 0, 0, 600, 240, 0, 0, 0, 1, 0]\n";
}  // namespace

TEST(CameraModel, CameraInfoYamlRoundTrip)
{
  const CameraInfo c = distorted();
  const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + "/cam_rt.yaml";
  save_camera_info(c, path);
  const CameraInfo l = load_camera_info(path);
  EXPECT_EQ(l.width, 640);
  EXPECT_EQ(l.height, 480);
  EXPECT_EQ(l.camera_name, "webcam");
  EXPECT_EQ(l.distortion_model, "plumb_bob");
  EXPECT_TRUE(l.camera_matrix.isApprox(c.camera_matrix, 1e-12));
  ASSERT_EQ(l.distortion.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_DOUBLE_EQ(l.distortion[i], c.distortion[i]);
  }
  EXPECT_TRUE(l.projection.leftCols<3>().isApprox(c.camera_matrix, 1e-12));
  EXPECT_NO_THROW(load_camera_info(write("cam_valid.yaml", kValid)));
}

TEST(CameraModel, MissingOrMalformedFieldsNameFileAndField)
{
  std::string text = kValid;
  text.replace(text.find("image_height: 480\n"), 18, "");
  try {
    load_camera_info(write("cam_no_height.yaml", text));
    FAIL() << "no exception";
  } catch (const CalibrationFileError & e) {
    EXPECT_EQ(e.field(), "image_height");
    EXPECT_NE(std::string(e.what()).find("cam_no_height.yaml"), std::string::npos);
  }
  text = kValid;
  text.replace(text.find("0, 600, 240, 0, 0, 1]"), 21, "0, 600, 240, 0, 0]");
  try {
    load_camera_info(write("cam_short_k.yaml", text));
    FAIL() << "no exception";
  } catch (const CalibrationFileError & e) {
    EXPECT_EQ(e.field(), "camera_matrix.data");
  }
  text = kValid;
  text.replace(text.find("data: [0.1"), 10, "data: [abc");
  try {
    load_camera_info(write("cam_bad_d.yaml", text));
    FAIL() << "no exception";
  } catch (const CalibrationFileError & e) {
    EXPECT_EQ(e.field(), "distortion_coefficients.data[0]");
  }
  try {
    load_camera_info(std::string(MANTIS_TEST_BINARY_DIR) + "/no_such_camera.yaml");
    FAIL() << "no exception";
  } catch (const CalibrationFileError & e) {
    EXPECT_NE(std::string(e.what()).find("no_such_camera.yaml"), std::string::npos);
  }
  EXPECT_THROW(load_camera_info(write("cam_garbage.yaml", "[1, 2")), CalibrationFileError);
}

TEST(CameraModel, RaysInvertProjectionWithDistortion)
{
  const CameraModel m(distorted());
  for (double u : {0.0, 100.3, 322.9, 500.5, 639.0}) {
    for (double v : {0.0, 77.7, 239.4, 479.0}) {
      const Eigen::Vector3d r = m.ray(u, v);
      EXPECT_DOUBLE_EQ(r.z(), 1.0);
      const Eigen::Vector2d px = m.project(2.5 * r);
      EXPECT_NEAR(px.x(), u, 1e-4);
      EXPECT_NEAR(px.y(), v, 1e-4);
      const Eigen::Vector3f rf = m.ray_fast(static_cast<float>(u), static_cast<int>(v));
      if (v == std::floor(v)) {
        // Table interpolation between neighbouring columns: well below 1e-3 px.
        EXPECT_NEAR(rf.x(), r.x(), 1e-3 / 620.0);
        EXPECT_NEAR(rf.y(), r.y(), 1e-3 / 620.0);
      }
    }
  }
}

TEST(CameraModel, InvalidCameraInfoIsRejected)
{
  CameraInfo c = distorted();
  c.width = 0;
  EXPECT_THROW(CameraModel{c}, std::invalid_argument);
  c = distorted();
  c.distortion_model = "equidistant";
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = distorted();
  c.camera_matrix(0, 0) = -1.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}
