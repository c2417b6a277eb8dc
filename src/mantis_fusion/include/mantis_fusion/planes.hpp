#pragma once
/// @file planes.hpp
/// Dominant planes of an organised point cloud by greedy region growing with a smoothness
/// constraint (Rabbani, van den Heuvel & Vosselman 2006; PCL's RegionGrowing is the reference
/// formulation): seeds are taken in order of increasing surface variation; a region absorbs image
/// neighbours whose normal is within an angle of the current point's normal (and that are not across
/// a depth jump), and grows further only from absorbed points of low surface variation. Each region's
/// plane is fitted by least squares (PCA); non-planar regions (RMS residual too large) are dropped;
/// coplanar regions are merged; finally every plane absorbs adjacent, unassigned points within an
/// inlier distance (pixels near object contacts and edges, where normals are blurred).
/// Grid neighbours replace PCL's k-d tree search: the cloud is organised, so the 4-neighbourhood is
/// exact and O(1), which is what keeps a 640x480 frame within a few tens of milliseconds.

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mantis_fusion/normals.hpp"

namespace mantis_fusion {

struct PlaneParams {
  /// Smoothness constraint: maximum angle between the normals of neighbouring points (degrees).
  double max_normal_angle_deg = 6.0;
  /// Points with surface variation (NormalMap::curvature) below this grow the region further.
  double max_seed_curvature = 0.01;
  /// Neighbours farther apart than this fraction of the depth are not connected (depth jump).
  double max_relative_neighbour_distance = 0.03;
  /// Regions with fewer points are discarded.
  int min_region_points = 800;
  /// Regions whose plane-fit RMS residual exceeds this (metres) are discarded as non-planar.
  double max_rms_residual = 0.012;
  /// Coplanar merge: normals within this angle (degrees) ...
  double merge_angle_deg = 4.0;
  /// ... and each centroid within this distance (metres) of the other plane.
  double merge_distance = 0.02;
  /// Final expansion: adjacent unassigned points within this distance (metres) of a plane join it.
  double inlier_distance = 0.012;
  /// Final expansion: ... provided their normal (when defined) is within this angle (degrees).
  double inlier_normal_angle_deg = 30.0;

  void validate() const;
};

struct Plane {
  /// Unit normal oriented toward the camera and offset: normal . p + d = 0 (camera frame, metres).
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  float d = 0.0f;
  /// CV_8UC1 of the cloud's size, 255 on inliers.
  cv::Mat inliers;
  int inlier_count = 0;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  /// In-plane principal axes (unit) and the inliers' extent along them (max - min, metres).
  Eigen::Vector3f axis_major = Eigen::Vector3f::Zero();
  Eigen::Vector3f axis_minor = Eigen::Vector3f::Zero();
  Eigen::Vector2f extent = Eigen::Vector2f::Zero();
  /// Surface area covered by the inliers (sum of pixel footprints, m^2).
  float area = 0.0f;
  /// RMS point-to-plane distance of the inliers (metres).
  float rms_residual = 0.0f;

  /// Signed distance of a point to the plane (positive on the camera's side).
  float signed_distance(const Eigen::Vector3f& p) const { return normal.dot(p) + d; }
};

/// Extracts planes from an organised CV_32FC3 cloud and its normals (compute_normals()).
/// Result sorted by decreasing inlier count. Throws std::invalid_argument on bad inputs.
std::vector<Plane> extract_planes(const cv::Mat& points, const NormalMap& normals, const PlaneParams& params = {});

/// Convenience: computes the normals first.
std::vector<Plane> extract_planes(const cv::Mat& points, const PlaneParams& params = {},
                                  const NormalParams& normal_params = {});

/// Which planes are floor and desk tops, given an up direction.
struct SupportParams {
  /// Up direction (gravity opposite) in the cloud's frame; need not be unit. Default: camera
  /// optical frame with the camera level (y down).
  Eigen::Vector3f up = Eigen::Vector3f(0.0f, -1.0f, 0.0f);
  /// A plane is horizontal when its normal is within this angle (degrees) of +-up.
  double horizontal_tolerance_deg = 15.0;
  /// The floor is the lowest horizontal plane of at least this area (m^2).
  double min_floor_area = 0.5;
  /// Desk tops: upward-facing horizontal planes at least this high above the floor (metres).
  double min_desk_height = 0.3;

  void validate() const;
};

struct DeskTop {
  size_t plane = 0;      ///< index into the plane list
  float height = 0.0f;   ///< mean height of its inliers above the floor plane (metres)
};

struct SupportSurfaces {
  std::vector<size_t> horizontal;  ///< indices of horizontal planes, largest first
  std::optional<size_t> floor;     ///< index of the floor plane, if found
  std::vector<DeskTop> desks;      ///< only when a floor was found
};

SupportSurfaces find_support_surfaces(const std::vector<Plane>& planes, const SupportParams& params = {});

/// Index of the horizontal plane (within tolerance_deg of up) with most inliers, if any.
std::optional<size_t> largest_horizontal_plane(const std::vector<Plane>& planes, const Eigen::Vector3f& up,
                                               double tolerance_deg);

}  // namespace mantis_fusion
