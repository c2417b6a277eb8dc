// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_FUSION__COMPONENTS__FUSION_NODE_HPP_
#define MANTIS_FUSION__COMPONENTS__FUSION_NODE_HPP_

/// @file
/// FusionNode: camera image + scanner depth -> dense depth (super-resolution MRF), normals,
/// organised cloud with normals, dominant planes with the floor identified.
///
/// Subscribes (reliable, keep_last 2):
///   /camera/image_raw    sensor_msgs/msg/Image (rgb8, bgr8 or mono8)
///   /scanner/depth       sensor_msgs/msg/Image (32FC1 metres on the camera raster, NaN = none)
///   /camera/camera_info  sensor_msgs/msg/CameraInfo (latest kept)
///   Image and depth are paired by equal stamps (ExactTimeSynchronizer, queue 4).
/// Publishes (reliable, keep_last 2), stamped and framed like the depth input:
///   /fusion/depth    sensor_msgs/msg/Image 32FC1 metres
///   /fusion/normals  sensor_msgs/msg/Image 32FC3 unit normals toward the camera, NaN = none
///   /fusion/points   sensor_msgs/msg/PointCloud2 organised x y z normal_x normal_y normal_z (float32)
///   /fusion/planes   mantis_msgs/msg/PlaneArray (floor_index, heights above the floor)
/// Parameters:
///   mrf.budget_s (double, 0.15 s)        time budget of the MRF per frame (anytime solver)
///   mrf.smoothness_weight (double, 10)   MRF lambda (see mantis_fusion::MrfParams)
///   mrf.enabled (bool, true)             false: pass the scanner depth through
///   planes.min_inliers (int, 800)        smallest plane reported
///   up_in_camera (double[3], [0, -0.852, -0.523])  world up in the optical frame (camera
///                                        pitched 0.55 rad down, the simulator's mount)
#include <memory>
#include <vector>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_msgs/msg/plane_array.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/synchronizer.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"

namespace mantis_fusion
{

class FusionNode : public mantis::Node
{
public:
  struct Params
  {
    double mrf_budget_s = 0.15;
    double smoothness_weight = 10.0;
    bool mrf_enabled = true;
    int min_inliers = 800;
    std::vector<double> up_in_camera{0.0, -0.852, -0.523};
  };

  explicit FusionNode(const mantis::NodeOptions & options);

  /// Frames fused so far.
  uint64_t frames() const {return frames_;}

private:
  using Image = sensor_msgs::msg::Image;
  Params declare_params();
  void fuse(const std::shared_ptr<const Image> & image, const std::shared_ptr<const Image> & depth);

  Params params_;
  std::shared_ptr<const sensor_msgs::msg::CameraInfo> info_;
  mantis::ExactTimeSynchronizer<Image, Image> sync_{4};
  std::shared_ptr<mantis::Subscription<Image>> image_sub_, depth_sub_;
  std::shared_ptr<mantis::Subscription<sensor_msgs::msg::CameraInfo>> info_sub_;
  std::shared_ptr<mantis::Publisher<Image>> depth_pub_, normals_pub_;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::PointCloud2>> points_pub_;
  std::shared_ptr<mantis::Publisher<mantis_msgs::msg::PlaneArray>> planes_pub_;
  uint64_t frames_ = 0;
};

}  // namespace mantis_fusion

#endif  // MANTIS_FUSION__COMPONENTS__FUSION_NODE_HPP_
