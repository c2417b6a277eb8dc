// Line-laser scanner (as in the STAIR paper): a vertical laser sheet on a
// rotating stage mounted beside the camera sweeps the scene; each frame is the
// camera image with the stripe. Everything is in the camera optical frame.
//
// Geometry (LaserGeometry): the stage rotates about `axis` through `origin`; at
// stage angle theta the beam direction is zero_direction and the sheet's fan
// direction is fan_direction, both rotated about `axis` by theta + angle_offset.
// The laser plane at theta passes through `origin` with normal beam x fan.
// Nominal: origin (0.3, 0, 0) (30 cm right of the camera), axis = fan = +y
// (image down), zero_direction = +z. The true geometry differs from the nominal
// by LaserCalibrationError, so a scanner must be calibrated.
//
// Image model per frame: the ambient camera image (rendered once) plus a
// Gaussian stripe where camera rays meet the true laser plane, with intensity
// from the 532 nm reflectance, the specular fraction, the incidence angle and
// the range from the laser (1/r fan spreading); laser shadows (no line of sight
// from the surface to the laser origin) get no stripe; sensor noise (seeded,
// drawn once into `noise_bank` images that the frames cycle through).
// Camera rays are traced once (ambient image + G-buffer of hit points, normals,
// reflectance); per frame each row is searched for the sub-pixel crossing of the
// plane between neighbouring pixels on one surface, and only those crossings get
// a shadow ray to the laser and a Gaussian profile (sigma from the camera blur and
// the sheet thickness seen at that surface). The stripe therefore lies exactly
// on the true plane, which the tests check to ~0.01 px; no stripe is drawn
// across a depth discontinuity.
//
//   mantis_sim::LaserSweep sweep(renderer, K, T_world_camera, {});
//   for (const mantis_sim::LaserFrame& f : sweep) { use(f.image, f.encoder_angle, f.true_plane); }
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <iterator>
#include <memory>
#include <opencv2/core.hpp>

#include "mantis_sim/camera.hpp"
#include "mantis_sim/renderer.hpp"

namespace mantis_sim
{

/// Plane n . p = offset in the camera frame (n unit).
struct LaserPlane
{
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double offset = 0.0;
  double signed_distance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
};

struct LaserGeometry
{
  Eigen::Vector3d origin{0.3, 0.0, 0.0};
  Eigen::Vector3d axis{0.0, 1.0, 0.0};
  Eigen::Vector3d zero_direction{0.0, 0.0, 1.0};
  Eigen::Vector3d fan_direction{0.0, 1.0, 0.0};
  double angle_offset = 0.0;  ///< added to the stage angle [rad]
  /// The laser plane at stage angle `theta`.
  LaserPlane plane(double theta) const;
  /// Unit beam direction (centre of the fan) at stage angle `theta`.
  Eigen::Vector3d beam(double theta) const;
};

/// Difference between the true and the nominal geometry.
struct LaserCalibrationError
{
  Eigen::Vector3d origin_offset{0.002, -0.0015, 0.003};  ///< [m]
  double axis_tilt_x = 0.004;  ///< rotation of the stage axis about camera x [rad]
  double axis_tilt_z = -0.003; ///< rotation of the stage axis about camera z [rad]
  double sheet_tilt = 0.003;   ///< rotation of the fan within the sheet about the beam [rad]
  double angle_offset = 0.005; ///< encoder zero offset [rad]
};

struct LaserScannerParams
{
  LaserGeometry nominal;
  LaserCalibrationError calibration_error;
  int frames = 600;
  double sweep_center = -0.245;  ///< stage angle at mid-sweep [rad] (beam through the optical axis at ~1.2 m)
  double sweep_range = 1.3963;   ///< total sweep [rad] (80 deg: 70 deg field of view plus overscan)
  int encoder_ticks = 16384;     ///< encoder counts per revolution (angle quantisation)
  double frame_period = 0.01;    ///< [s] between frames (600 frames in 6 s)
  double sheet_sigma = 0.0006;   ///< Gaussian sheet half-thickness sigma [m]
  double blur_sigma = 0.7;       ///< camera blur [px]
  double peak = 200.0;           ///< stripe peak (8-bit) for reflectance 1, normal incidence, 1 m
  Eigen::Vector3d channel_gain{0.25, 1.0, 0.15};  ///< RGB response to 532 nm
  CameraEffects effects;         ///< exposure, vignetting, noise and seed of the frames
  int noise_bank = 8;            ///< pre-drawn noise images cycled over the frames
  int threads = 2;
  uint64_t seed = 0;             ///< noise seed for the frames
  void validate() const;         ///< throws std::invalid_argument naming the field
};

/// One frame of a sweep.
struct LaserFrame
{
  int index = 0;
  double time = 0.0;            ///< index * frame_period [s]
  double stage_angle = 0.0;     ///< commanded mechanical angle [rad]
  double encoder_angle = 0.0;   ///< stage angle as the encoder reports it (quantised)
  LaserPlane true_plane;        ///< exact plane lighting this frame (ground truth)
  LaserPlane nominal_plane;     ///< plane computed from encoder_angle and the nominal geometry
  cv::Mat image;                ///< CV_8UC3 RGB
};

class LaserSweep
{
public:
  /// Renders the ambient image and G-buffer once. `renderer` must outlive the sweep.
  LaserSweep(const Renderer& renderer, const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& T_world_camera,
             const LaserScannerParams& params);
  ~LaserSweep();
  LaserSweep(const LaserSweep&) = delete;
  LaserSweep& operator=(const LaserSweep&) = delete;

  int frame_count() const;
  /// Frame `index` (0..frame_count()-1). Thread-safe; deterministic.
  LaserFrame frame(int index) const;
  /// Calls `callback` for every frame in order (frames computed in parallel batches).
  void for_each(const std::function<void(const LaserFrame&)>& callback) const;

  double stage_angle(int index) const;
  double encoder_angle(int index) const;
  LaserPlane true_plane(int index) const;
  LaserPlane nominal_plane(int index) const;
  const LaserGeometry& true_geometry() const;
  const LaserGeometry& nominal_geometry() const;
  /// Camera image without the laser (with the sweep's effects but no noise).
  const cv::Mat& ambient_image() const;
  /// Ground truth of the ambient render (depth, masks, boxes).
  const RenderResult& ambient_render() const;
  const CameraIntrinsics& intrinsics() const;

  /// Input iterator over the frames (each dereference renders the frame).
  class Iterator
  {
  public:
    using iterator_category = std::input_iterator_tag;
    using value_type = LaserFrame;
    using difference_type = std::ptrdiff_t;
    using pointer = const LaserFrame*;
    using reference = const LaserFrame&;
    Iterator(const LaserSweep* sweep, int index) : sweep_(sweep), index_(index) {}
    const LaserFrame& operator*();
    Iterator& operator++()
    {
      ++index_;
      return *this;
    }
    bool operator==(const Iterator& o) const { return index_ == o.index_; }
    bool operator!=(const Iterator& o) const { return index_ != o.index_; }

  private:
    const LaserSweep* sweep_;
    int index_;
    LaserFrame current_;
    int current_index_ = -1;
  };
  Iterator begin() const { return Iterator(this, 0); }
  Iterator end() const { return Iterator(this, frame_count()); }

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The true geometry: `nominal` perturbed by `error`.
LaserGeometry apply_calibration_error(const LaserGeometry& nominal, const LaserCalibrationError& error);

}  // namespace mantis_sim
