// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_DETECTION__COMPONENTS__BOX_GEOMETRY_HPP_
#define MANTIS_DETECTION__COMPONENTS__BOX_GEOMETRY_HPP_

/// @file
/// Metric extent of a 2-D detection from the depth inside its box: what DetectorNode publishes
/// on /detections_3d. Plain C++ (cv::Mat, Eigen), no runtime.
///
/// The pixels of the box with depth are back-projected into the camera optical frame; the
/// object is taken as the pixels within `depth_band_m` of the median depth (the nearest surface
/// group, which drops the desk top or wall seen around the object), and its centre and size are
/// the middle and spread of the `trim` .. 1 - `trim` quantiles along each camera axis (robust
/// to stray edge pixels).

#include <optional>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/features3d.hpp"

namespace mantis::detection
{

struct BoxGeometryParams
{
  double depth_band_m = 0.12;  ///< kept pixels: |z - median z| <= this [m]
  double trim = 0.05;          ///< quantile trimmed at each end of each axis, in [0, 0.5)
  int min_points = 5;          ///< fewer valid pixels => no geometry
  void validate() const;       ///< throws std::invalid_argument naming the field
};

struct BoxGeometry
{
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< camera optical frame [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    ///< extent along x, y, z of that frame [m]
  int points = 0;                                    ///< pixels used
};

/// std::nullopt when the box holds fewer than `min_points` usable depth pixels. `depth` is
/// CV_32FC1 metres (NaN or <= 0 = none); the box is clipped to the image.
std::optional<BoxGeometry> box_geometry(const cv::Mat & depth, const Box & box,
  const CameraIntrinsics & intrinsics, const BoxGeometryParams & params = {});

}  // namespace mantis::detection

#endif  // MANTIS_DETECTION__COMPONENTS__BOX_GEOMETRY_HPP_
