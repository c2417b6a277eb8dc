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
///                        with input = "depth", or instead
///   /scanner/points      sensor_msgs/msg/PointCloud2 with input = "points": the scanner's organised
///                        cloud on the camera raster (width x height = the image's), the float32
///                        field "z" being the depth (NaN = none); its z values are exactly the
///                        /scanner/depth image, so both inputs give the same results
///   /camera/camera_info  sensor_msgs/msg/CameraInfo (latest kept)
///   Image and depth (or cloud) are paired by equal stamps (ExactTimeSynchronizer, queue 4); a pair
///   complete before the first camera_info waits for it (the latest such pair is kept).
/// Publishes (reliable, keep_last 2), stamped and framed like the depth input:
///   /fusion/depth    sensor_msgs/msg/Image 32FC1 metres
///   /fusion/normals  sensor_msgs/msg/Image 32FC3 unit normals toward the camera, NaN = none
///   /fusion/points   sensor_msgs/msg/PointCloud2 organised x y z normal_x normal_y normal_z (float32)
///   /fusion/planes   mantis_msgs/msg/PlaneArray (floor_index, heights above the floor)
/// Parameters:
///   input (string, "depth")              "depth": /scanner/depth; "points": /scanner/points
///   mrf.budget_s (double, 0.15 s)        wall-time budget of the MRF stage per frame (anytime solver;
///                                        building the solver included)
///   mrf.max_cg_iterations (int, 0)       > 0: the MRF budget is this many full-scale CG iterations
///                                        instead of time (mrf.budget_s ignored), so the fused
///                                        depth is a function of the inputs alone (bit-identical
///                                        on playback); 0 = time budget
///   mrf.smoothness_weight (double, 10)   MRF lambda (see mantis_fusion::MrfParams)
///   mrf.enabled (bool, true)             false: pass the scanner depth through
///   planes.min_inliers (int, 800)        smallest plane reported
///   up_in_camera (double[3], [0, -0.852, -0.523])  world up in the optical frame (camera
///                                        pitched 0.55 rad down, the simulator's mount)
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mantis_interfaces/serialization.hpp"
#include "mantis_msgs/msg/plane_array.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/synchronizer.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"

namespace cv
{
class Mat;
}

namespace mantis_fusion
{

class FusionNode : public mantis::Node
{
public:
  struct Params
  {
    std::string input = "depth";   ///< "depth" | "points"
    double mrf_budget_s = 0.15;
    int64_t mrf_max_cg_iterations = 0;
    double smoothness_weight = 10.0;
    bool mrf_enabled = true;
    int min_inliers = 800;
    std::vector<double> up_in_camera{0.0, -0.852, -0.523};
  };

  explicit FusionNode(const mantis::NodeOptions & options);

  /// Frames fused so far.
  uint64_t frames() const {return frames_.load();}

  /// Test hook: the image and depth messages of the last fused pair (addresses of the objects the
  /// subscriptions delivered), nullptr before the first. Zero-copy tests compare them with what the
  /// publisher handed out.
  const void * last_image_address() const {return last_image_.load();}
  const void * last_depth_address() const {return last_depth_.load();}
  /// Test hook (input = "points"): the cloud message of the last fused pair, nullptr before the
  /// first (and always with input = "depth").
  const void * last_cloud_address() const {return last_cloud_.load();}
  /// Test hook: messages serialised by this node's four output publishers (0 while no subscriber
  /// outside the process is matched).
  uint64_t serialization_count() const;

private:
  using Image = sensor_msgs::msg::Image;
  Params declare_params();
  using PointCloud2 = sensor_msgs::msg::PointCloud2;
  void fuse(const std::shared_ptr<const Image> & image, const std::shared_ptr<const Image> & depth);
  void fuse_cloud(const std::shared_ptr<const Image> & image, const std::shared_ptr<const PointCloud2> & cloud);
  /// The fusion itself, on a depth image (CV_32FC1 on the image raster) stamped by `header`.
  void fuse_depth(const Image & image, const cv::Mat & depth, const std_msgs::msg::Header & header);

  Params params_;
  std::shared_ptr<const sensor_msgs::msg::CameraInfo> info_;
  /// The latest pair that arrived before any camera_info (fused when the first one comes).
  std::function<void()> pending_fuse_;   ///< a pair that completed before the first camera_info
  mantis::ExactTimeSynchronizer<Image, Image> sync_{4};
  mantis::ExactTimeSynchronizer<Image, PointCloud2> cloud_sync_{4};
  std::shared_ptr<mantis::Subscription<Image>> image_sub_, depth_sub_;
  std::shared_ptr<mantis::Subscription<PointCloud2>> cloud_sub_;
  std::shared_ptr<mantis::Subscription<sensor_msgs::msg::CameraInfo>> info_sub_;
  std::shared_ptr<mantis::Publisher<Image>> depth_pub_, normals_pub_;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::PointCloud2>> points_pub_;
  std::shared_ptr<mantis::Publisher<mantis_msgs::msg::PlaneArray>> planes_pub_;
  std::atomic<uint64_t> frames_{0};
  std::atomic<const void *> last_image_{nullptr}, last_depth_{nullptr}, last_cloud_{nullptr};
};

}  // namespace mantis_fusion

#endif  // MANTIS_FUSION__COMPONENTS__FUSION_NODE_HPP_
