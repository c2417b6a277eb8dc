// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_DETECTION__COMPONENTS__DETECTOR_NODE_HPP_
#define MANTIS_DETECTION__COMPONENTS__DETECTOR_NODE_HPP_

/// @file
/// mantis_detection::DetectorNode — the trained detectors (mantis::detection::ModelSet) on the
/// fused RGB-D scene of each scan. A thin adapter: message <-> cv::Mat, parameters; the
/// detectors and the box geometry live in the plain library.
///
/// Subscribes (reliable, keep_last 2; intra-process zero-copy when composed):
///   /camera/image_raw    sensor_msgs/msg/Image       rgb8, bgr8 or mono8
///   /fusion/depth        sensor_msgs/msg/Image       32FC1 metres on the image raster, NaN = none
///   /fusion/planes       mantis_msgs/msg/PlaneArray  dominant planes, floor_index
///   /camera/camera_info  sensor_msgs/msg/CameraInfo  latest kept (intrinsics k)
///   /scanner/depth       sensor_msgs/msg/Image       32FC1 on the image raster, NaN = no laser
///                        return; only when `detector` or `baseline_detector` reads it (the
///                        return features, the no-return channel of patch_3d's dictionaries:
///                        ModelSet::needs_scanner_depth); the latest 4 kept
///   Image, depth and planes are paired by equal stamps (ExactTimeSynchronizer, queue 4); a scene
///   complete before the first camera_info waits for it (the latest such scene is kept), and so
///   does one whose /scanner/depth of the same stamp has not come yet (a waiting scene replaced by
///   the next one is dropped with a warning).
/// Publishes (reliable, keep_last 10), header = the image's (stamp, camera_optical_frame):
///   /detections          vision_msgs/msg/Detection2DArray  `detector`'s detections: bbox (centre,
///                        size in pixels), results[0].hypothesis.class_id = class name,
///                        .score = probability, id = index in this array; best first within
///                        each class
///   /detections_3d       vision_msgs/msg/Detection3DArray  the same detections with depth in the
///                        box: bbox.center.position and bbox.size in the camera optical frame [m]
///                        (see box_geometry.hpp), id = the index of the 2-D detection in
///                        /detections; a box without depth is left out
///   /detections_baseline vision_msgs/msg/Detection2DArray  `baseline_detector`'s detections of
///                        the same scene (only when baseline_detector is not ""), published after
///                        /detections and /detections_3d
/// Pipelining: a baseline_detector that needs only the image (patch_2d) runs on the node's own
/// worker thread as soon as an image (and a camera_info) is in, while the scanner is still
/// sweeping (ScannerDriver publishes the image at the start of the sweep); the scene's main
/// detector then does not wait for it, and /detections_baseline follows /detections as soon as
/// both are done. The baseline's detections are the same as when it ran after the main detector
/// (it reads nothing but the image and the intrinsics). Any other baseline_detector runs after the
/// main one on the complete scene.
/// Parameters:
///   models_dir        string    ""          model directory with manifest.yaml; "" = the installed
///                                           share/mantis_detection/models, else the workspace's
///                                           config/models
///   detector          string    "combined"  patch_2d | patch_3d | features_3d | combined
///   baseline_detector string    "patch_2d"  second detector for /detections_baseline; "" = none
///   classes           string[]  []          classes to report ([] = every class of the manifest)
///   min_probability   double    0.5         detections below are dropped, in [0, 1]
///   depth_band_m      double    0.12        3-D extent: pixels within this of the median depth [m]
///   up_in_camera      double[3] [0, -0.852, -0.523]  world up in the optical frame (as FusionNode)
///   horizontal_tolerance_deg double 15      planes passed to the detectors as support candidates:
///                                           the floor and those within this of horizontal (as the
///                                           training scenes, mantis_fusion::find_support_surfaces)
/// A missing or malformed model directory, an unknown detector or class makes the constructor
/// throw (mantis::detection::ModelFileError naming the file and field, or std::invalid_argument
/// naming the parameter), so a container reports a failed load and keeps running.

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <Eigen/Core>

#include "mantis_msgs/msg/plane_array.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/node_options.hpp"
#include "mantis_runtime/synchronizer.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "vision_msgs/msg/detection3_d_array.hpp"

namespace mantis::detection
{
class ModelSet;
}

namespace mantis_detection
{

class DetectorNode : public mantis::Node
{
public:
  struct Params
  {
    std::string models_dir;
    std::string detector = "combined";
    std::string baseline_detector = "patch_2d";
    std::vector<std::string> classes;
    double min_probability = 0.5;
    double depth_band_m = 0.12;
    std::vector<double> up_in_camera{0.0, -0.852, -0.523};
    double horizontal_tolerance_deg = 15.0;
  };

  explicit DetectorNode(const mantis::NodeOptions & options);
  ~DetectorNode() override;

  /// Scenes processed so far.
  uint64_t scenes() const {return scenes_;}
  /// Wall time of the last scene's `detector` run (without the baseline) [s].
  double last_detect_seconds() const {return last_detect_s_;}
  /// Image-only baseline runs finished by the worker thread so far (each image once).
  uint64_t baselines_computed() const;
  const Params & params() const {return params_;}

private:
  using Image = sensor_msgs::msg::Image;
  using PlaneArray = mantis_msgs::msg::PlaneArray;
  struct BaselineTask;
  Params declare_params();
  /// The image-only baseline of `image` (queued on the worker thread when not already), or
  /// nullptr when the baseline is not image-only or there is no camera_info yet.
  std::shared_ptr<BaselineTask> baseline_task(const std::shared_ptr<const Image> & image);
  void baseline_worker();
  void detect(const std::shared_ptr<const Image> & image, const std::shared_ptr<const Image> & depth,
    const std::shared_ptr<const PlaneArray> & planes);

  Params params_;
  Eigen::Vector3d up_;
  std::unique_ptr<mantis::detection::ModelSet> models_;
  std::shared_ptr<const sensor_msgs::msg::CameraInfo> info_;
  struct Pending
  {
    std::shared_ptr<const Image> image, depth;
    std::shared_ptr<const PlaneArray> planes;
  };
  std::optional<Pending> pending_;  ///< a scene complete before the first camera_info
  std::deque<std::shared_ptr<const Image>> returns_;  ///< latest /scanner/depth messages
  std::optional<Pending> awaiting_returns_;  ///< a scene whose /scanner/depth has not come yet
  /// /scanner/depth, subscribed only when the detectors read it
  std::shared_ptr<mantis::Subscription<Image>> returns_sub_;
  mantis::ExactTimeSynchronizer<Image, Image, PlaneArray> sync_{4};
  std::shared_ptr<mantis::Subscription<Image>> image_sub_, depth_sub_;
  std::shared_ptr<mantis::Subscription<PlaneArray>> planes_sub_;
  std::shared_ptr<mantis::Subscription<sensor_msgs::msg::CameraInfo>> info_sub_;
  std::shared_ptr<mantis::Publisher<vision_msgs::msg::Detection2DArray>> detections_pub_;
  std::shared_ptr<mantis::Publisher<vision_msgs::msg::Detection3DArray>> detections_3d_pub_;
  std::shared_ptr<mantis::Publisher<vision_msgs::msg::Detection2DArray>> baseline_pub_;
  uint64_t scenes_ = 0;
  double last_detect_s_ = 0.0;

  // Image-only baseline on its own thread (see "Pipelining" above).
  bool baseline_image_only_ = false;
  std::shared_ptr<const Image> last_image_;      ///< latest image (its baseline starts with the info)
  std::mutex baseline_mutex_;
  std::condition_variable baseline_cv_;
  std::deque<std::shared_ptr<BaselineTask>> baseline_queue_;  ///< to run, oldest first
  std::deque<std::shared_ptr<BaselineTask>> baseline_tasks_;  ///< latest few images' tasks
  bool baseline_stop_ = false;
  std::atomic<uint64_t> baselines_computed_{0};
  std::thread baseline_thread_;
};

/// The model directory used when the `models_dir` parameter is empty.
std::string default_models_dir();

}  // namespace mantis_detection

#endif  // MANTIS_DETECTION__COMPONENTS__DETECTOR_NODE_HPP_
