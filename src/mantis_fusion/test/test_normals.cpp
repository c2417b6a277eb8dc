#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Core>

#include "mantis_fusion/camera_model.hpp"
#include "mantis_fusion/normals.hpp"

namespace mf = mantis_fusion;

TEST(Normals, TiltedPlaneNormalsAreAccurateAndFaceTheCamera) {
  const mf::PinholeCamera cam{525.0, 525.0, 319.5, 239.5};
  // Plane n.p + d = 0 with n toward the camera.
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, -1.0).normalized();
  const double d = 2.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.001);
  cv::Mat depth(480, 640, CV_32FC1);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      depth.at<float>(v, u) = static_cast<float>(-d / n.dot(ray) + noise(rng));
    }
  }
  // 10 % missing pixels.
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      if (uni(rng) < 0.1) depth.at<float>(v, u) = std::numeric_limits<float>::quiet_NaN();
    }
  }
  const auto nm = mf::compute_normals(mf::depth_to_points(depth, cam));
  double sum_err = 0.0;
  int count = 0, undefined = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const cv::Vec3f q = nm.normals.at<cv::Vec3f>(v, u);
      if (!std::isfinite(q[0])) {
        ++undefined;
        continue;
      }
      const Eigen::Vector3d e(q[0], q[1], q[2]);
      EXPECT_NEAR(e.norm(), 1.0, 1e-4);
      ASSERT_GT(e.dot(n), 0.0) << "normal not oriented toward the camera at " << u << "," << v;
      sum_err += std::acos(std::min(1.0, e.dot(n))) * 180.0 / 3.14159265358979;
      ++count;
    }
  }
  EXPECT_LT(sum_err / count, 1.5);  // mean angular error, degrees
  EXPECT_LT(undefined, 480 * 640 * 0.12);
}

TEST(Normals, NoNormalAcrossADepthStep) {
  const mf::PinholeCamera cam{500.0, 500.0, 49.5, 49.5};
  cv::Mat depth(100, 100, CV_32FC1, cv::Scalar(1.0f));
  depth(cv::Rect(50, 0, 50, 100)).setTo(2.0f);
  const auto nm = mf::compute_normals(mf::depth_to_points(depth, cam));
  EXPECT_FALSE(std::isfinite(nm.normals.at<cv::Vec3f>(50, 49)[0]));
  EXPECT_FALSE(std::isfinite(nm.normals.at<cv::Vec3f>(50, 50)[0]));
  const cv::Vec3f far = nm.normals.at<cv::Vec3f>(50, 20);
  EXPECT_NEAR(far[2], -1.0f, 1e-3);
  EXPECT_NEAR(nm.curvature.at<float>(50, 20), 0.0f, 1e-4);
}
