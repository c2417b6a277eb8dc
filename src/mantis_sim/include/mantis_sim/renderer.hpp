// Ray-traced camera of the simulated world (Embree, hidden behind a pimpl).
//
//   mantis_sim::Renderer renderer(world);                 // builds the scene once
//   auto T_world_camera = base_pose_to_isometry(x, y, yaw) * CameraMount{}.T_base_camera();
//   mantis_sim::RenderResult r = renderer.render(CameraIntrinsics{}, T_world_camera, {});
//   // r.rgb (CV_8UC3, RGB order), r.depth (CV_32FC1 metres along optical z, NaN = nothing),
//   // r.instance (CV_32SC1, object index + 1, 0 = not an object), r.class_mask (CV_8UC1, ClassId),
//   // r.boxes (visible 2-D boxes with occlusion).
//
// Lighting: ambient + point lights (irradiance I/r^2, soft shadows when radius > 0)
// + area/window lights (sampled rectangles). A light inside a room lights only
// surfaces in that room (walls block it anyway; this saves shadow rays); lights
// outside every room light everything. Diffuse + Phong specular shading.
// Two worker threads by default.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "mantis_sim/camera.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim
{

/// The visible part of one object in an image.
struct ObjectBox
{
  int instance = 0;            ///< object index in World::objects + 1
  std::string object_id;
  uint8_t class_id = 0;
  cv::Rect box;                ///< bounding box of the visible pixels
  int visible_pixels = 0;
  int unoccluded_pixels = 0;   ///< pixels the object covers when rendered alone
  double visible_fraction = 0; ///< visible_pixels / unoccluded_pixels
  double occluded_fraction = 0;///< 1 - visible_fraction
  bool truncated = false;      ///< the unoccluded object leaves the image
};

struct RenderOptions
{
  CameraEffects effects;
  bool boxes = true;  ///< compute ObjectBox list (costs an extra object-alone pass per visible object)
};

struct RenderResult
{
  cv::Mat rgb;         ///< CV_8UC3, RGB channel order
  cv::Mat depth;       ///< CV_32FC1, metres along optical z, NaN where no surface
  cv::Mat instance;    ///< CV_32SC1
  cv::Mat class_mask;  ///< CV_8UC1 (ClassId)
  std::vector<ObjectBox> boxes;
};

/// Per-pixel surface data of a render, in the camera optical frame; what the
/// laser scanner model needs to light pixels without re-tracing camera rays.
struct GBuffer
{
  int width = 0;
  int height = 0;
  std::vector<Eigen::Vector3f> point;      ///< hit point (camera frame); NaN when no hit
  std::vector<Eigen::Vector3f> normal;     ///< unit normal facing the camera
  std::vector<float> laser_reflectance;    ///< diffuse reflectance at 532 nm
  std::vector<float> specular;             ///< specular fraction
};

/// First surface along a ray.
struct SurfaceHit
{
  bool hit = false;
  double distance = 0.0;  ///< along the unit direction [m]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit, facing the ray origin
  Material material;      ///< with the texture's albedo at the hit
  int instance = 0;       ///< object index + 1, 0 otherwise
  uint8_t class_id = 0;
};

class Renderer
{
public:
  /// Builds the scene of `world` (copied). Throws std::invalid_argument for
  /// inconsistent worlds (see validate_world) or bad object parameters.
  explicit Renderer(const World& world, int threads = 2);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Render a camera image with ground truth. `T_world_camera` maps optical-frame points to the map frame.
  RenderResult render(const CameraIntrinsics& intrinsics, const Eigen::Isometry3d& T_world_camera,
                      const RenderOptions& options = {}, GBuffer* gbuffer = nullptr) const;

  /// First hit along origin + t * direction (direction need not be unit), t in (t_min, t_max] metres.
  SurfaceHit cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min = 1e-4,
                      double t_max = 1e3) const;
  /// True when something lies strictly between `from` and `to` (ends excluded by `epsilon` metres).
  bool occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double epsilon = 1e-4) const;

  /// Move a door leaf (angle in [0, pi/2]); updates the scene. Not thread-safe with render().
  void set_door_angle(size_t door_index, double angle);

  /// Turn the lever of a door (angle in [0, kMaxLeverAngle]); updates the handle geometry.
  /// Rendering only: the latch logic is press_door_handle() on the World. Not thread-safe with render().
  void set_door_lever(size_t door_index, double lever_angle);

  /// The world as rendered (door angles included).
  const World& world() const;

  /// Number of triangles in the scene (for the benchmark).
  size_t triangle_count() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis_sim
