#pragma once
/// @file normals.hpp
/// Per-pixel surface normals of an organised point cloud (camera frame) by the covariance method:
/// the normal at pixel p is the eigenvector of the smallest eigenvalue of the covariance of the valid
/// points in a (2r+1)^2 window around p, computed in constant time per pixel from integral images of
/// the coordinates and their products. Normals are oriented toward the camera (n . p < 0).

#include <opencv2/core.hpp>

namespace mantis_fusion {

struct NormalParams {
  /// Half size of the square window in pixels (window = 2r+1 pixels wide).
  int window_radius = 5;
  /// Minimum number of valid points in the window for a normal to be computed.
  int min_valid_points = 6;
  /// A pixel whose 4-neighbours differ from it in depth by more than this fraction of its depth is
  /// treated as lying on a depth discontinuity and gets no normal (avoids normals averaged across a
  /// foreground/background step).
  double max_relative_depth_jump = 0.05;

  void validate() const;
};

struct NormalMap {
  cv::Mat normals;    ///< CV_32FC3 unit normals toward the camera; NaN where undefined
  cv::Mat curvature;  ///< CV_32FC1 surface variation lambda_min / (lambda_0 + lambda_1 + lambda_2), in [0, 1/3]; NaN where undefined
};

/// @param points organised CV_32FC3 cloud in the camera frame (metres; NaN = missing).
/// Throws std::invalid_argument for a wrong type or bad parameters.
NormalMap compute_normals(const cv::Mat& points, const NormalParams& params = {});

}  // namespace mantis_fusion
