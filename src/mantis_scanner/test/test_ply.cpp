#include <mantis_scanner/ply.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

using namespace mantis_scanner;

TEST(Ply, AsciiAndBinaryRoundTrip)
{
  std::vector<PlyPoint> pts{{0.1f, -0.2f, 1.25f, 17.0f}, {1e-3f, 2.5f, 0.75f, 255.0f}, {-1.f, 0.f, 3.f, 0.f}};
  for (PlyFormat f : {PlyFormat::kAscii, PlyFormat::kBinaryLittleEndian}) {
    const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + (f == PlyFormat::kAscii ? "/a.ply" : "/b.ply");
    write_ply(path, pts, f);
    const auto back = read_ply(path);
    ASSERT_EQ(back.size(), pts.size());
    for (size_t i = 0; i < pts.size(); ++i) {
      EXPECT_NEAR(back[i].x, pts[i].x, 1e-6f);
      EXPECT_NEAR(back[i].y, pts[i].y, 1e-6f);
      EXPECT_NEAR(back[i].z, pts[i].z, 1e-6f);
      EXPECT_NEAR(back[i].intensity, pts[i].intensity, 1e-6f);
    }
  }
}

TEST(Ply, OrganisedCloudSkipsNoReturnPixels)
{
  cv::Mat cloud(2, 3, CV_32FC4, cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  cloud.at<cv::Vec4f>(0, 1) = cv::Vec4f(0.1f, 0.2f, 1.0f, 9.0f);
  cloud.at<cv::Vec4f>(1, 2) = cv::Vec4f(-0.1f, 0.0f, 2.0f, 3.0f);
  const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + "/organised.ply";
  write_ply(path, cloud, PlyFormat::kBinaryLittleEndian);
  const auto back = read_ply(path);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_FLOAT_EQ(back[1].z, 2.0f);
}

TEST(Ply, UnreadableOrBrokenFilesThrow)
{
  EXPECT_THROW(read_ply(std::string(MANTIS_TEST_BINARY_DIR) + "/missing.ply"), std::runtime_error);
  const std::string path = std::string(MANTIS_TEST_BINARY_DIR) + "/trunc.ply";
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
    "property float z\nend_header\n1 2 3\n";
  EXPECT_THROW(read_ply(path), std::runtime_error);
  EXPECT_THROW(write_ply("/nonexistent_dir/x.ply", std::vector<PlyPoint>{}, PlyFormat::kAscii), std::runtime_error);
}
