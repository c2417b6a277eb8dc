#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>

#include "mantis_fusion/camera_model.hpp"
#include "mantis_fusion/pcd_io.hpp"
#include "mantis_fusion/planes.hpp"

namespace mf = mantis_fusion;

namespace {

constexpr double kPi = 3.14159265358979323846;

mf::PinholeCamera kinect() { return mf::PinholeCamera{525.0, 525.0, 319.5, 239.5}; }

/// Ray-casts planes n.p + d = 0 (first hit along each pixel ray) into a depth image; label = plane index.
void render_planes(const std::vector<Eigen::Vector4d>& planes, cv::Mat& depth, cv::Mat& label, double noise, unsigned seed,
                   const std::function<bool(int, const Eigen::Vector3d&)>& accept = {}) {
  const auto cam = kinect();
  depth.create(480, 640, CV_32FC1);
  label.create(480, 640, CV_32SC1);
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0.0, noise);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      double best = std::numeric_limits<double>::infinity();
      int bl = -1;
      for (size_t k = 0; k < planes.size(); ++k) {
        const Eigen::Vector3d n = planes[k].head<3>();
        const double den = n.dot(ray);
        if (std::abs(den) < 1e-9) continue;
        const double z = -planes[k](3) / den;
        if (z > 0.1 && z < best && (!accept || accept(static_cast<int>(k), ray * z))) {
          best = z;
          bl = static_cast<int>(k);
        }
      }
      depth.at<float>(v, u) = bl >= 0 ? static_cast<float>(best + g(rng)) : std::numeric_limits<float>::quiet_NaN();
      label.at<int>(v, u) = bl;
    }
  }
}

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(static_cast<double>(a.normalized().cast<double>().dot(b.normalized()))))) * 180.0 / kPi;
}

}  // namespace

TEST(Planes, RecoversFloorWallAndDeskWithSmallAngleAndOffsetErrors) {
  // Camera 1.2 m above a floor, pitched down 30 degrees; a wall 3 m ahead; a desk top 0.75 m high
  // covering part of the view. Planes in the camera frame (n toward the camera, n.p + d = 0).
  const double pitch = 30.0 * kPi / 180.0;
  // World up expressed in the camera frame (y down, z forward, camera pitched down).
  const Eigen::Vector3d up(0.0, -std::cos(pitch), -std::sin(pitch));
  const Eigen::Vector3d fwd(0.0, -std::sin(pitch), std::cos(pitch));  // horizontal forward
  const double cam_h = 1.2;
  std::vector<Eigen::Vector4d> planes;
  planes.emplace_back(up.x(), up.y(), up.z(), cam_h);              // floor: up.p = -1.2
  planes.emplace_back(-fwd.x(), -fwd.y(), -fwd.z(), 3.0);          // wall: fwd.p = 3
  planes.emplace_back(up.x(), up.y(), up.z(), cam_h - 0.75);       // desk top: up.p = -0.45
  cv::Mat depth, label;
  // The desk top only exists for 1.0 < forward distance < 2.0 (a finite slab).
  render_planes(planes, depth, label, 0.001, 7, [&](int k, const Eigen::Vector3d& p) {
    if (k != 2) return true;
    const double f = fwd.dot(p);
    return f > 1.0 && f < 2.0 && p.x() > -0.6 && p.x() < 0.6;
  });
  cv::Mat points = mf::depth_to_points(depth, kinect());
  const auto result = mf::extract_planes(points);
  ASSERT_GE(result.size(), 3u);
  // Match each ground-truth plane to the extracted plane with most overlap.
  for (int k = 0; k < 3; ++k) {
    cv::Mat gt = label == k;
    int best = -1;
    int best_overlap = 0;
    for (size_t i = 0; i < result.size(); ++i) {
      const int o = cv::countNonZero(gt & result[i].inliers);
      if (o > best_overlap) {
        best_overlap = o;
        best = static_cast<int>(i);
      }
    }
    ASSERT_GE(best, 0) << "plane " << k;
    const auto& p = result[static_cast<size_t>(best)];
    const Eigen::Vector3d n = planes[k].head<3>();
    EXPECT_LT(angle_deg(p.normal, n), 0.5) << "plane " << k;
    EXPECT_NEAR(p.d, planes[k](3), 0.01) << "plane " << k;
    EXPECT_GT(p.normal.cast<double>().dot(n), 0.0) << "normal must face the camera, plane " << k;
    const double iou = static_cast<double>(best_overlap) / cv::countNonZero(gt | result[static_cast<size_t>(best)].inliers);
    EXPECT_GT(iou, 0.9) << "plane " << k;
    EXPECT_LT(p.rms_residual, 0.004);
  }
  mf::SupportParams sp;
  sp.up = up.cast<float>();
  const auto support = mf::find_support_surfaces(result, sp);
  ASSERT_TRUE(support.floor.has_value());
  EXPECT_LT(angle_deg(result[*support.floor].normal, up), 0.5);
  EXPECT_NEAR(result[*support.floor].d, cam_h, 0.01);
  ASSERT_EQ(support.desks.size(), 1u);
  EXPECT_NEAR(support.desks[0].height, 0.75, 0.01);
  // Desk extent: 1.2 m wide; its depth extent (1 m forward) is partly hidden, so only bound it.
  const auto& desk = result[support.desks[0].plane];
  EXPECT_NEAR(std::max(desk.extent.x(), desk.extent.y()), 1.2, 0.05);
  EXPECT_GT(desk.area, 0.3f);
}

TEST(Planes, RejectsCylinderAsNonPlanar) {
  // A vertical cylinder of radius 0.3 m, 2 m in front of a wall: the wall is one plane, the
  // cylinder must not produce a plane with a large region.
  const auto cam = kinect();
  cv::Mat depth(480, 640, CV_32FC1);
  cv::Mat on_cyl(480, 640, CV_8UC1, cv::Scalar(0));
  const double r = 0.3, cz = 2.0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const double rx = (u - cam.cx) / cam.fx;
      // Ray (rx, ry, 1) t hits x^2 + (z - cz)^2 = r^2 (axis along y).
      const double a = rx * rx + 1.0, b = -2.0 * cz, c = cz * cz - r * r;
      const double disc = b * b - 4 * a * c;
      double z = 3.0;  // wall at z = 3
      if (disc >= 0.0) {
        z = (-b - std::sqrt(disc)) / (2 * a);
        on_cyl.at<uint8_t>(v, u) = 255;
      }
      depth.at<float>(v, u) = static_cast<float>(z);
    }
  }
  const auto planes = mf::extract_planes(mf::depth_to_points(depth, cam));
  ASSERT_FALSE(planes.empty());
  EXPECT_LT(angle_deg(planes[0].normal, Eigen::Vector3d(0, 0, -1)), 0.5);
  EXPECT_NEAR(planes[0].d, 3.0, 0.005);
  const int cyl = cv::countNonZero(on_cyl);
  for (const auto& p : planes) {
    EXPECT_LT(cv::countNonZero(p.inliers & on_cyl), cyl / 4) << "a plane covers much of the cylinder";
  }
}

TEST(Planes, MosdLargestHorizontalPlaneMatchesLabelledTable) {
  const std::string dir = std::string(MANTIS_SHARED_DATA_DIR) + "/pcl_scans/mosd";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "real data folder " << dir << " absent";
  int files = 0;
  for (const char* name : {"learn0", "learn1", "learn33", "learn34", "learn35", "learn36", "learn37", "learn38"}) {
    const std::string path = dir + "/" + name + ".pcd";
    if (!std::filesystem::exists(path)) continue;
    ++files;
    const auto cloud = mf::load_organized_pcd(path);
    ASSERT_FALSE(cloud.label.empty()) << path;
    const auto planes = mf::extract_planes(cloud.points);
    // Kinect held above the table looking down: up is roughly -y; the table is the largest plane
    // within 50 degrees of it.
    const auto table = mf::largest_horizontal_plane(planes, Eigen::Vector3f(0, -1, 0), 50.0);
    ASSERT_TRUE(table.has_value()) << path;
    cv::Mat valid(cloud.points.size(), CV_8UC1);
    for (int v = 0; v < valid.rows; ++v) {
      for (int u = 0; u < valid.cols; ++u) valid.at<uint8_t>(v, u) = std::isfinite(cloud.points.at<cv::Vec3f>(v, u)[2]) ? 255 : 0;
    }
    cv::Mat gt = (cloud.label >= 1) & (cloud.label <= 9) & valid;
    const cv::Mat& mask = planes[*table].inliers;
    const double iou = static_cast<double>(cv::countNonZero(gt & mask)) / cv::countNonZero(gt | mask);
    EXPECT_GE(iou, 0.9) << path << " (table normal " << planes[*table].normal.transpose() << ")";
    std::printf("%s: IoU %.4f, %zu planes, table n = (%.3f %.3f %.3f) d = %.3f rms %.4f\n", name, iou, planes.size(),
                planes[*table].normal.x(), planes[*table].normal.y(), planes[*table].normal.z(), planes[*table].d,
                planes[*table].rms_residual);
  }
  if (files == 0) GTEST_SKIP() << "no learn*.pcd in " << dir;
}

TEST(Planes, InvalidParametersAreRejected) {
  mf::PlaneParams p;
  p.max_normal_angle_deg = 0.0;
  cv::Mat pts(10, 10, CV_32FC3, cv::Scalar(0, 0, 1));
  EXPECT_THROW(mf::extract_planes(pts, p), std::invalid_argument);
  EXPECT_THROW(mf::extract_planes(cv::Mat(10, 10, CV_32FC1)), std::invalid_argument);
}
