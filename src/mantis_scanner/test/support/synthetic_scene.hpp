// Synthetic laser-line scanner scenes for tests and the benchmark: a pinhole camera looking at
// planes, boxes and cylinders, lit by a laser sheet (Gaussian cross-section, rays from the
// laser's origin so that shadows are real) plus ambient light and Gaussian noise.
#pragma once

#include <mantis_scanner/camera_model.hpp>
#include <mantis_scanner/triangulation.hpp>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <vector>

namespace mantis_scanner::synthetic
{

struct Primitive
{
  enum class Kind { kRectangle, kBox, kCylinder };
  Kind kind = Kind::kRectangle;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  /// Rectangle: axis_u, axis_v span it (half sizes in half_extent x, y), normal = u x v.
  /// Box: axis-aligned, half extents. Cylinder: axis along y (camera down), radius = half_extent.x,
  /// half height = half_extent.y.
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  Eigen::Vector3d half_extent = Eigen::Vector3d::Ones();
  double albedo = 1.0;
};

class Scene
{
public:
  void add_rectangle(const Eigen::Vector3d & centre, const Eigen::Vector3d & axis_u,
    const Eigen::Vector3d & axis_v, double half_u, double half_v, double albedo = 1.0);
  void add_box(const Eigen::Vector3d & centre, const Eigen::Vector3d & half_extent, double albedo = 1.0);
  void add_cylinder(const Eigen::Vector3d & centre, double radius, double height, double albedo = 1.0);
  /// Nearest hit with t in (t_min, t_max); returns the primitive index or -1.
  int intersect(const Eigen::Vector3d & origin, const Eigen::Vector3d & dir, double t_min, double t_max,
    double & t) const;
  const std::vector<Primitive> & primitives() const {return prims_;}

private:
  std::vector<Primitive> prims_;
};

struct RenderOptions
{
  double sheet_sigma_m = 0.0025;   ///< laser sheet Gaussian sigma across the plane
  double laser_amplitude = 170.0;  ///< peak signal on albedo 1
  double ambient = 35.0;           ///< ambient level on albedo 1
  double noise_sigma = 2.0;
  bool color = true;               ///< CV_8UC3 BGR with a green laser, else CV_8UC1
  std::uint64_t seed = 1;
};

/// Renders frames of a static scene for varying laser planes.
class Renderer
{
public:
  Renderer(const CameraInfo & camera, const Scene & scene, const Eigen::Vector3d & laser_origin,
    const RenderOptions & options);

  /// Frame for the given laser plane; noise seeded by (options.seed, frame_index).
  cv::Mat render(const Plane & laser, int frame_index) const;
  /// True depth (z) per pixel, NaN where the ray misses everything.
  const cv::Mat & depth() const {return depth_;}
  /// Index of the primitive seen per pixel (-1 = none), CV_32SC1.
  const cv::Mat & primitive_ids() const {return ids_;}
  /// True sub-pixel stripe column per row (NaN where the laser does not light a visible surface
  /// point on that row, including laser shadow).
  std::vector<float> true_columns(const Plane & laser) const;
  /// True when the surface point seen at pixel (u, v) is reached by the laser (no shadow).
  bool lit(int u, int v) const;

private:
  CameraInfo camera_;
  Scene scene_;
  Eigen::Vector3d origin_;
  RenderOptions opt_;
  cv::Mat depth_;   // CV_32FC1
  cv::Mat ids_;     // CV_32SC1
  cv::Mat points_;  // CV_32FC3 hit points
  cv::Mat lit_;     // CV_8UC1 1 = visible from the laser origin
};

/// The stage of the synthetic scanner: laser at `origin`, sheet rotating about the camera's
/// y axis through the origin, plane angle 0 = the sheet containing the z direction.
StageModel vertical_sweep_stage(const Eigen::Vector3d & origin);

}  // namespace mantis_scanner::synthetic
