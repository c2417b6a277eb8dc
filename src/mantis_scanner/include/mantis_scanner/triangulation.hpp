// Triangulation of stripe samples with the laser plane, and resampling of a sweep onto the
// camera raster (organised cloud + registered depth image).
//
// Each stripe sample (row v, sub-pixel column u) gives the undistorted camera ray r(u, v),
// intersected with the laser plane n.x + d = 0 of its frame: p = -d / (n.r) r. Between the
// stripes of consecutive frames along a row, depth is interpolated linearly onto the integer
// pixel columns the stripe swept over (the STAIR scanner's resampling), unless the two samples
// differ in depth by more than gap_threshold_m or in column by more than max_column_gap_px —
// so laser shadows and depth discontinuities stay NaN. Where two pairs cover a pixel the
// nearer surface wins, which makes the result independent of the order of the pairs.
#pragma once

#include <mantis_scanner/camera_model.hpp>
#include <mantis_scanner/stripe.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mantis_scanner
{

/// Plane n.x + d = 0 with |n| = 1.
struct Plane
{
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();
  double d = 0.0;

  double signed_distance(const Eigen::Vector3d & p) const {return normal.dot(p) + d;}
  /// Same plane with |n| = 1 and d >= 0 (throws std::invalid_argument on a zero normal).
  Plane normalised() const;
  Plane transformed(const Eigen::Isometry3d & T_new_old) const;
};

/// A laser plane that rotates about an axis with the stage (STAIR's scanner), or a fixed plane
/// (turntable scanners: encoder_scale = 0, or an identity rotation).
///
/// plane_at_angle(a) = base_plane rotated by (a + angle_offset_rad) about the axis through
/// axis_point with direction axis_direction; plane_at_ticks(t) = plane_at_angle(t * encoder_scale).
struct StageModel
{
  Plane base_plane;
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_direction = Eigen::Vector3d::UnitY();
  double angle_offset_rad = 0.0;
  double encoder_scale_rad_per_tick = 0.0;
  /// True when the laser rotates with the stage (false: the plane is fixed to the camera).
  bool rotating = false;

  Plane plane_at_angle(double stage_angle_rad) const;
  Plane plane_at_ticks(double ticks) const;
};

/// Loads laser.yaml (fields: plane {normal [3], d}; optional stage {axis_point [3],
/// axis_direction [3], angle_offset_rad, encoder_scale_rad_per_tick}); throws
/// CalibrationFileError naming the file and field.
StageModel load_laser_calibration(const std::string & path);
/// Writes laser.yaml; `rms_mm` and `points` are written as fit statistics when >= 0.
void save_laser_calibration(
  const StageModel & model, const std::string & path, double rms_mm = -1.0, long points = -1);

struct TriangulationParams
{
  /// Samples with less contrast are dropped (weak peaks), grey levels.
  double min_contrast = 20.0;
  /// Samples wider than this are dropped (grazing incidence), px.
  double max_width_px = 20.0;
  /// Smallest angle between the camera ray and the laser plane (poor triangulation), deg.
  double min_ray_plane_angle_deg = 5.0;
  double min_range_m = 0.05;
  double max_range_m = 10.0;
  /// Raster interpolation: no interpolation across a depth step larger than this, m.
  double gap_threshold_m = 0.02;
  /// Raster interpolation: no interpolation across more columns than this, px.
  double max_column_gap_px = 8.0;

  void validate() const;
};

/// One triangulated stripe sample.
struct ScanPoint
{
  float x, y, z;     ///< camera optical frame, m
  float intensity;   ///< peak signal
  float contrast;    ///< peak contrast above background
  float width;       ///< FWHM, px
  float column;      ///< sub-pixel column
  int row;
  int frame;
};

/// Triangulates the found rows of a profile; appends accepted points to `out` and returns how
/// many were appended.
size_t triangulate_profile(
  const CameraModel & camera, const Plane & laser_plane, const StripeProfile & profile,
  const TriangulationParams & params, int frame_index, std::vector<ScanPoint> & out);

namespace detail
{
/// One row's triangulated stripe sample inside the sweep resampler (not API).
struct RowSample
{
  float column = 0.0f;
  float z = 0.0f;
  float x = 0.0f;
  float y = 0.0f;
  float intensity = 0.0f;
  float contrast = 0.0f;
  float width = 0.0f;
  bool valid = false;
};
}  // namespace detail

/// A sweep resampled onto the camera raster. All images have the camera's size.
struct ScanResult
{
  cv::Mat depth;      ///< CV_32FC1, z in metres, NaN = no return
  cv::Mat cloud;      ///< CV_32FC4 x y z intensity per pixel, NaN where no return
  cv::Mat contrast;   ///< CV_32FC1 interpolated peak contrast, NaN where no return
  cv::Mat width;      ///< CV_32FC1 interpolated FWHM, px, NaN where no return
  std::vector<ScanPoint> samples;  ///< the triangulated stripe samples themselves
  int frames = 0;

  size_t valid_pixels() const;
};

struct SweepParams
{
  StripeParams stripe;
  TriangulationParams triangulation;
  /// Worker threads for the per-row work of each frame.
  int threads = 1;
  /// Half width of a region of interest around the previous frame's stripe, px; rows without a
  /// stripe in the previous frame are searched fully. 0 = always search whole rows.
  int roi_half_width_px = 0;
  /// Also keep every ScanPoint in ScanResult::samples.
  bool keep_samples = true;

  void validate() const;
};

/// Streaming sweep processing: frames are added one by one, each is extracted, triangulated and
/// merged into the raster immediately, so the result is complete when the last frame is in.
class SweepProcessor
{
public:
  SweepProcessor(const CameraModel & camera, const SweepParams & params);

  /// Clears the raster and starts a new sweep.
  void start_sweep();
  /// Processes one frame (CV_8UC3 BGR or CV_8UC1) with the laser plane it was taken with.
  void add_frame(const cv::Mat & frame, const Plane & laser_plane);
  /// Same, with the plane from the stage model at the given stage angle.
  void add_frame(const cv::Mat & frame, const StageModel & stage, double stage_angle_rad);

  StripeExtractor & extractor() {return extractor_;}
  const StripeProfile & last_profile() const {return profiles_[current_];}
  const ScanResult & result() const {return result_;}
  /// Moves the result out and starts a new sweep.
  ScanResult take_result();

private:
  const CameraModel & camera_;
  SweepParams params_;
  StripeExtractor extractor_;
  StripeProfile profiles_[2];
  std::vector<detail::RowSample> samples_[2];
  std::vector<ColumnRange> ranges_;
  int current_ = 0;
  ScanResult result_;
};

/// Batch reference: extracts every frame, triangulates all samples, then resamples the
/// sweep. Gives the same ScanResult as feeding the frames to a SweepProcessor.
ScanResult process_sweep(
  const CameraModel & camera, const SweepParams & params, const std::vector<cv::Mat> & frames,
  const std::vector<Plane> & laser_planes);

/// Resampling alone: per-frame profiles and planes (in sweep order) onto the raster.
ScanResult resample_sweep(
  const CameraModel & camera, const TriangulationParams & params,
  const std::vector<StripeProfile> & profiles, const std::vector<Plane> & laser_planes);

}  // namespace mantis_scanner
