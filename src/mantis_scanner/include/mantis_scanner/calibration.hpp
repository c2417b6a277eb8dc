// Calibration of the scanner: camera intrinsics from checkerboard images, the laser plane
// from checkerboard images with the laser line on the board, the stage rotation axis from
// planes at several stage angles, and the scanner-to-manipulator transform from point
// correspondences.
#pragma once

#include <mantis_scanner/camera_model.hpp>
#include <mantis_scanner/stripe.hpp>
#include <mantis_scanner/triangulation.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mantis_scanner
{

/// Checkerboard: inner corners per row (cols) and per column (rows), square size in metres.
struct BoardSpec
{
  int cols = 0;
  int rows = 0;
  double square_m = 0.0;

  /// Parses "COLSxROWS" (e.g. "8x6"); throws std::invalid_argument naming the text.
  static BoardSpec parse(const std::string & cols_x_rows, double square_m);
  void validate() const;
  /// Board-frame corner positions (z = 0), row-major as findChessboardCorners orders them.
  std::vector<cv::Point3f> object_points() const;
};

/// Progress callback: (index, total, file, message).
using ProgressFn = std::function<void(size_t, size_t, const std::string &, const std::string &)>;

/// Finds and refines the inner corners; returns false when the board is not found.
bool find_board_corners(
  const cv::Mat & image, const BoardSpec & board, std::vector<cv::Point2f> & corners,
  int subpix_window = 11);

struct CameraCalibrationOptions
{
  bool fix_aspect_ratio = false;   ///< fx / fy fixed (to 1 unless initial values are given)
  bool zero_tangent_dist = false;
  int subpix_window = 11;          ///< cornerSubPix half window, px
};

struct CameraCalibrationResult
{
  CameraInfo info;
  double rms_px = 0.0;                       ///< RMS reprojection error over all corners
  std::vector<std::string> used_images;
  std::vector<std::string> rejected_images;  ///< board not found
};

/// Calibrates a plumb_bob camera from checkerboard image files (all the same size). Throws
/// std::invalid_argument when a file cannot be read, sizes differ or fewer than 3 boards
/// are found.
CameraCalibrationResult calibrate_camera(
  const std::vector<std::string> & image_files, const BoardSpec & board,
  const CameraCalibrationOptions & options = {}, const ProgressFn & progress = {});

struct PlaneFitOptions
{
  int robust_iterations = 3;  ///< refits after dropping outliers
  double outlier_sigma = 3.0; ///< drop points beyond this many robust sigmas (1.4826 MAD)
};

struct PlaneFit
{
  Plane plane;
  double rms_m = 0.0;     ///< RMS distance of the inliers
  size_t inliers = 0;
  size_t total = 0;
};

/// Least-squares plane (SVD of the centred points), then robust refits. Throws
/// std::invalid_argument for fewer than 3 points or degenerate (collinear) points.
PlaneFit fit_plane(const std::vector<Eigen::Vector3d> & points, const PlaneFitOptions & options = {});

/// Stripe settings for a laser line across a checkerboard: green channel, a 15 px row top-hat
/// removing the squares.
inline StripeParams board_stripe_params()
{
  StripeParams p;
  p.tophat_width_px = 15;
  return p;
}

struct LaserCalibrationOptions
{
  StripeParams stripe = board_stripe_params();
  /// Stripe points are kept inside the board polygon: the inner-corner grid grown by this many
  /// squares on every side (1 = the outer edge of the printed squares; the default 2 reaches one
  /// square into the white border that boards are printed with).
  double board_margin_squares = 2.0;
  /// Per image, the stripe points on the board lie on one 3-D line (laser plane x board plane):
  /// a seeded RANSAC line fit keeps the points within this distance and drops false peaks
  /// (square corners, reflections), m. 0 = keep all.
  double line_inlier_m = 0.0015;
  /// Images with fewer line inliers than this contribute nothing.
  int min_points_per_image = 20;
  std::uint32_t seed = 1;
  PlaneFitOptions fit;
};

/// Board-plane stripe points of one image.
struct LaserImagePoints
{
  std::string file;
  bool board_found = false;
  size_t candidates = 0;  ///< stripe points on the board before the line fit
  std::vector<Eigen::Vector3d> points_camera;
};

struct LaserCalibrationResult
{
  PlaneFit fit;
  std::vector<LaserImagePoints> images;
};

/// Stripe points of one checkerboard image with the laser on the board, in the camera frame.
/// `laser_off`, when given, is a frame of the same board pose without the laser (same size and
/// type): the corners are found in it, and the stripe is extracted against it as the ambient
/// frame (which also enables StripeParams::saturation_fallback on the white squares).
LaserImagePoints laser_points_from_image(
  const CameraModel & camera, const cv::Mat & image, const BoardSpec & board,
  const LaserCalibrationOptions & options, int subpix_window = 11, const cv::Mat & laser_off = cv::Mat());

/// Fits the laser plane to the stripe points of all images. Throws std::invalid_argument when
/// a file is unreadable or fewer than 3 points are found.
LaserCalibrationResult calibrate_laser_plane(
  const CameraModel & camera, const std::vector<std::string> & image_files, const BoardSpec & board,
  const LaserCalibrationOptions & options = {}, const ProgressFn & progress = {});

/// A laser plane measured at a stage encoder reading (ticks, or any unit the stage reports).
struct PlaneAtAngle
{
  Plane plane;
  double ticks = 0.0;
};

/// Fits the rotation axis through planes measured at several stage positions (the line all
/// planes contain, least squares) and the linear model rotation = scale * ticks + offset of each
/// plane relative to the first one. The returned model has base_plane = the first plane,
/// encoder_scale_rad_per_tick = scale, angle_offset_rad = offset and rotating = true, so that
/// plane_at_ticks(t) reproduces the measured planes. `rms_axis_m` receives the RMS distance of
/// the axis point from the planes. `known_scale_rad_per_tick` > 0 (the encoder's resolution
/// from its data sheet, 2 pi / counts per revolution) fixes the scale, and only the offset is
/// fitted: planes seen over a limited range of angles determine the scale poorly, and its error
/// grows with the angle away from them. Throws std::invalid_argument for fewer than 2 planes or
/// parallel planes.
StageModel fit_stage_model(const std::vector<PlaneAtAngle> & planes, double * rms_axis_m = nullptr,
  double known_scale_rad_per_tick = 0.0);

/// One stripe sample (pixel ray already undistorted: x = (u - cx) / fx style coordinates) seen at
/// a stage encoder reading.
struct RayAtTicks
{
  double ray_x = 0.0;  ///< undistorted normalised ray (ray_x, ray_y, 1)
  double ray_y = 0.0;
  double ticks = 0.0;
};

/// A flat board scanned at one pose (the STAIR calibration): stripe samples on the board, and
/// marked points of the board with the stage reading at which the stripe crossed each one, plus
/// the known distances between marks.
struct BoardScan
{
  std::vector<RayAtTicks> stripe;
  std::vector<RayAtTicks> marks;
  struct Distance
  {
    int a = 0;
    int b = 0;
    double metres = 0.0;
  };
  std::vector<Distance> distances;
};

struct StageRefinementOptions
{
  int restarts = 8;                  ///< random restarts around the initial model (plus itself)
  std::uint32_t seed = 1;
  double restart_axis_point_m = 0.01;
  double restart_axis_angle_deg = 1.0;
  double restart_scale_fraction = 0.01;
  double distance_weight = 1.0;      ///< weight of a distance residual relative to a coplanarity one
};

struct StageRefinementResult
{
  StageModel model;
  double coplanarity_rms_m = 0.0;    ///< RMS distance of the stripe points from their scan's plane
  double distance_rms_m = 0.0;       ///< RMS error of the mark distances
  double initial_coplanarity_rms_m = 0.0;
  double initial_distance_rms_m = 0.0;
  int best_restart = 0;              ///< 0 = started from the initial model
};

/// Refines a rotating-laser stage model (axis point and direction, base plane, encoder scale;
/// angle_offset_rad is held, being redundant with the base plane) by nonlinear least squares
/// (Ceres): every scan's stripe points must be coplanar (one free plane per scan) and the
/// distances between triangulated marks must match the known ones. Seeded random restarts
/// around `initial`; the lowest final cost wins. Throws std::invalid_argument without scans,
/// with a scan of fewer than 3 stripe samples, or a distance naming a missing mark.
StageRefinementResult refine_stage_model(
  const StageModel & initial, const std::vector<BoardScan> & scans, const StageRefinementOptions & options = {});

struct RigidFitOptions
{
  bool refine = true;            ///< Ceres refinement after the closed form
  double huber_loss_m = 0.0;     ///< > 0: Huber loss with this scale in the refinement
};

struct RigidFit
{
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  double rms_m = 0.0;            ///< RMS of |T p_source - p_target|
  double closed_form_rms_m = 0.0;
};

/// Scanner-to-manipulator (hand-eye with known correspondences): finds T with
/// p_target ~ T * p_source, e.g. p_target = forward-kinematics positions in arm_base,
/// p_source = the same points measured in the camera frame. Closed form (Umeyama, no scale)
/// followed by a Ceres refinement. Throws std::invalid_argument for fewer than 3 pairs or
/// mismatched sizes.
RigidFit fit_rigid_transform(
  const std::vector<Eigen::Vector3d> & p_source, const std::vector<Eigen::Vector3d> & p_target,
  const RigidFitOptions & options = {});

}  // namespace mantis_scanner
