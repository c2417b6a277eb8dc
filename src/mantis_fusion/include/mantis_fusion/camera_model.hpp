#pragma once
/// @file camera_model.hpp
/// Pinhole intrinsics and back-projection of depth images to organised point clouds.
/// Frame: camera_optical_frame (z forward, x right, y down), metres.

#include <opencv2/core.hpp>

namespace mantis_fusion {

/// Pinhole intrinsics in pixels (no distortion: depth is expected rectified to the camera raster).
struct PinholeCamera {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;

  /// Throws std::invalid_argument naming the field when fx or fy is not positive/finite.
  void validate() const;
};

/// Back-projects a CV_32FC1 depth image (metres, NaN or <= 0 = missing) to an organised point cloud:
/// CV_32FC3 of the same size, p_camera = z * ((u - cx) / fx, (v - cy) / fy, 1); missing pixels are NaN.
cv::Mat depth_to_points(const cv::Mat& depth, const PinholeCamera& camera);

}  // namespace mantis_fusion
