// Copyright 2026 Mantis developers. Apache-2.0.
//
// Calibration of the simulated scanner as one would calibrate the real one: the simulator
// renders a printed checkerboard (mantis_sim object class "checkerboard") at many poses in
// front of the robot's camera; the camera is calibrated from those images (OpenCV, through
// mantis_scanner::calibrate_camera) and the laser stage from sweeps over the board at several
// poses (board pose from its corners, stripe points on the board lifted onto the board plane,
// one plane per encoder reading from the points of all board poses, then the rotation axis and
// encoder scale through fit_stage_model). Nothing is read from the simulator's ground truth:
// neither its lens, nor its depth, nor its laser planes.
//
// Also the check of the issue: a flat, plain board at a given distance scanned through the
// calibrated model, with the plane-fit residual and the error against the rendered depth.
#ifndef MANTIS_SCANNER__TOOLS__SIM_CHECKERBOARD_HPP_
#define MANTIS_SCANNER__TOOLS__SIM_CHECKERBOARD_HPP_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "mantis_scanner/calibration.hpp"
#include "mantis_scanner/camera_model.hpp"
#include "mantis_scanner/triangulation.hpp"

namespace mantis_scanner::sim
{

struct CheckerboardCalibrationOptions
{
  BoardSpec board{9, 7, 0.05};
  int camera_views = 24;        ///< board images for the intrinsics
  /// The intrinsics' board images are rendered at this many times the resolution and averaged
  /// over supersample x supersample blocks, as a sensor integrates light over each pixel. The
  /// simulator's camera samples one ray per pixel centre: its board edges are aliased staircases
  /// that put ~0.27 px RMS errors on the refined corners (~0.1 px at 3) and bias the
  /// calibration by their noise (cy 241.5 instead of 239.5 from 20 views at 1). 1 = off.
  int supersample = 3;
  /// Calibrate without tangential (decentring) distortion, p1 = p2 = 0. With them free, p1
  /// trades against cy: from 24 views at 0.1 px corner noise cx/cy scatter by 0.5/0.65 px
  /// instead of 0.19/0.27 px. The simulated lens has none, nor do most webcam lenses.
  bool zero_tangent_dist = true;
  /// Laser poses: also take a frame of each board pose with the laser off (the sweep's ambient
  /// frame), find the corners in it and extract the stripe against it.
  bool laser_off_frames = true;
  /// The stage encoder's resolution (counts per revolution) is taken as known, as from its data
  /// sheet; only the axis and the angle offset are fitted. false = fit the scale too.
  bool known_encoder_scale = true;
  int laser_poses = 9;          ///< board poses swept by the laser (3 across x depths); 0 = camera only
  int frames = 600;             ///< frames per sweep (the driver's default)
  int every = 3;                ///< use every N-th frame of each sweep
  std::uint64_t seed = 1;       ///< board poses and sensor noise
  std::string work_dir;         ///< where the board images are written (required)
  /// Given intrinsics (a camera.yaml calibrated before): the camera step is skipped.
  std::optional<CameraInfo> camera;
  std::function<void(const std::string &)> progress;
};

struct CheckerboardCalibration
{
  CameraInfo camera;
  double camera_rms_px = 0.0;
  int camera_images_used = 0;
  StageModel stage;
  int planes = 0;               ///< encoder readings that gave a laser plane
  double plane_rms_mm = 0.0;    ///< mean RMS of the per-reading plane fits
  double axis_rms_mm = 0.0;
  long points = 0;
};

/// Throws std::invalid_argument for bad options and std::runtime_error when too few boards or
/// planes are found.
CheckerboardCalibration calibrate_from_checkerboards(const CheckerboardCalibrationOptions & options);

struct FlatBoardCheck
{
  long points = 0;              ///< triangulated points on the board's central part
  double plane_rms_mm = 0.0;    ///< RMS residual of a plane fitted to them
  double mean_abs_error_mm = 0.0;   ///< against the rendered depth of the same pixels
  double p95_abs_error_mm = 0.0;
};

/// Sweeps a plain 0.8 m x 0.6 m board facing the camera at `distance_m` along the optical axis
/// with `stage` and `camera`, and scores the points on the board's central 60 % (away from the
/// image edges).
FlatBoardCheck check_flat_board(const CameraInfo & camera, const StageModel & stage,
  double distance_m, int frames = 600, std::uint64_t seed = 2);

}  // namespace mantis_scanner::sim

#endif  // MANTIS_SCANNER__TOOLS__SIM_CHECKERBOARD_HPP_
