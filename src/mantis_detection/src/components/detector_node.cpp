// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_detection/components/detector_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <future>
#include <set>
#include <stdexcept>
#include <utility>

#include "mantis_container/component.hpp"
#include "mantis_detection/components/box_geometry.hpp"
#include "mantis_detection/model_set.hpp"
#include "mantis_runtime/logging.hpp"

namespace mantis_detection
{

std::string default_models_dir()
{
  for (const char * dir : {MANTIS_DETECTION_INSTALLED_MODELS_DIR, MANTIS_DETECTION_SOURCE_MODELS_DIR}) {
    if (std::filesystem::exists(std::filesystem::path(dir) / "manifest.yaml")) {return dir;}
  }
  return MANTIS_DETECTION_INSTALLED_MODELS_DIR;
}

namespace
{
namespace det = mantis::detection;

const std::set<std::string> kDetectors{"patch_2d", "patch_3d", "features_3d", "combined"};

/// The message's pixels as a cv::Mat header (no copy; the message outlives the scene).
cv::Mat wrap(const sensor_msgs::msg::Image & img, int type)
{
  return cv::Mat(static_cast<int>(img.height), static_cast<int>(img.width), type,
           const_cast<uint8_t *>(img.data.data()), img.step);
}

/// The detectors' image of a message: rgb8 and mono8 wrapped (no copy), bgr8 reordered to RGB;
/// empty for any other encoding.
cv::Mat scene_image(const sensor_msgs::msg::Image & image)
{
  if (image.encoding == "rgb8") {return wrap(image, CV_8UC3);}
  if (image.encoding == "mono8") {return wrap(image, CV_8UC1);}
  if (image.encoding == "bgr8") {
    cv::Mat bgr = wrap(image, CV_8UC3);
    cv::Mat rgb(bgr.size(), CV_8UC3);
    const int from_to[] = {0, 2, 1, 1, 2, 0};
    cv::mixChannels(&bgr, 1, &rgb, 1, from_to, 3);
    return rgb;
  }
  return cv::Mat();
}

det::CameraIntrinsics intrinsics_of(const sensor_msgs::msg::CameraInfo & info)
{
  return {info.k[0], info.k[4], info.k[2], info.k[5]};
}

bool same_intrinsics(const det::CameraIntrinsics & a, const det::CameraIntrinsics & b)
{
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}

/// Tasks kept for lookup by the scene (the synchronizer's queue depth).
constexpr std::size_t kBaselineTasksKept = 4;
/// /scanner/depth messages kept for lookup by the scene's stamp.
constexpr std::size_t kReturnsKept = 4;

det::Plane to_plane(const mantis_msgs::msg::Plane & m)
{
  // Fusion's normals point toward the camera; for the floor and table tops below the camera
  // that is "up", the convention of mantis::detection::Plane.
  det::Plane p;
  p.normal = Eigen::Vector3d(m.coefficients[0], m.coefficients[1], m.coefficients[2]).normalized();
  p.offset = m.coefficients[3];
  return p;
}

vision_msgs::msg::ObjectHypothesisWithPose hypothesis(const det::ClassDetection & d)
{
  vision_msgs::msg::ObjectHypothesisWithPose h;
  h.hypothesis.class_id = d.class_name;
  h.hypothesis.score = d.probability;
  h.pose.pose.orientation.w = 1.0;
  return h;
}

std::unique_ptr<vision_msgs::msg::Detection2DArray> to_2d(const std::vector<det::ClassDetection> & ds,
  const std_msgs::msg::Header & header)
{
  auto out = std::make_unique<vision_msgs::msg::Detection2DArray>();
  out->header = header;
  for (size_t i = 0; i < ds.size(); ++i) {
    const det::ClassDetection & d = ds[i];
    vision_msgs::msg::Detection2D m;
    m.header = header;
    m.id = std::to_string(i);
    m.bbox.center.position.x = d.box.x + 0.5 * d.box.w;
    m.bbox.center.position.y = d.box.y + 0.5 * d.box.h;
    m.bbox.size_x = d.box.w;
    m.bbox.size_y = d.box.h;
    m.results.push_back(hypothesis(d));
    out->detections.push_back(std::move(m));
  }
  return out;
}

}  // namespace

/// One image's image-only baseline run on the worker thread.
struct DetectorNode::BaselineTask
{
  std::shared_ptr<const Image> image;
  det::CameraIntrinsics intrinsics;
  std::promise<std::vector<det::ClassDetection>> promise;  ///< set by the worker (value or exception)
  std::shared_future<std::vector<det::ClassDetection>> result = promise.get_future().share();
};

DetectorNode::Params DetectorNode::declare_params()
{
  Params p;
  p.models_dir = declare_parameter<std::string>("models_dir", "");
  p.detector = declare_parameter<std::string>("detector", p.detector);
  p.baseline_detector = declare_parameter<std::string>("baseline_detector", p.baseline_detector);
  p.classes = declare_parameter<std::vector<std::string>>("classes", p.classes);
  p.min_probability = declare_parameter<double>("min_probability", p.min_probability);
  p.depth_band_m = declare_parameter<double>("depth_band_m", p.depth_band_m);
  p.up_in_camera = declare_parameter<std::vector<double>>("up_in_camera", p.up_in_camera);
  p.horizontal_tolerance_deg = declare_parameter<double>("horizontal_tolerance_deg", p.horizontal_tolerance_deg);
  const std::string who = get_fully_qualified_name() + ": parameter ";
  if (p.models_dir.empty()) {p.models_dir = default_models_dir();}
  if (!kDetectors.count(p.detector)) {
    throw std::invalid_argument(who + "'detector': unknown detector '" + p.detector +
            "' (expected patch_2d, patch_3d, features_3d or combined)");
  }
  if (!p.baseline_detector.empty() && !kDetectors.count(p.baseline_detector)) {
    throw std::invalid_argument(who + "'baseline_detector': unknown detector '" + p.baseline_detector +
            "' (expected patch_2d, patch_3d, features_3d, combined or \"\")");
  }
  if (!(p.min_probability >= 0.0 && p.min_probability <= 1.0)) {
    throw std::invalid_argument(who + "'min_probability' must be in [0, 1], got " +
            std::to_string(p.min_probability));
  }
  if (p.up_in_camera.size() != 3 ||
    !(std::hypot(p.up_in_camera[0], p.up_in_camera[1], p.up_in_camera[2]) > 1e-6))
  {
    throw std::invalid_argument(who + "'up_in_camera' must be a non-zero 3-vector");
  }
  if (!(p.horizontal_tolerance_deg > 0.0 && p.horizontal_tolerance_deg < 90.0)) {
    throw std::invalid_argument(who + "'horizontal_tolerance_deg' must be in (0, 90), got " +
            std::to_string(p.horizontal_tolerance_deg));
  }
  if (!(p.depth_band_m > 0.0)) {
    throw std::invalid_argument(who + "'depth_band_m' must be > 0, got " + std::to_string(p.depth_band_m));
  }
  return p;
}

DetectorNode::DetectorNode(const mantis::NodeOptions & options)
: Node("detector_node", options), params_(declare_params()),
  up_(Eigen::Vector3d(params_.up_in_camera[0], params_.up_in_camera[1], params_.up_in_camera[2]).normalized())
{
  if (!std::filesystem::exists(std::filesystem::path(params_.models_dir) / "manifest.yaml")) {
    throw det::ModelFileError(get_fully_qualified_name() + ": parameter 'models_dir': '" +
            params_.models_dir + "/manifest.yaml' does not exist (train models with `mantis detect "
            "train` or set models_dir)");
  }
  models_ = std::make_unique<det::ModelSet>(det::ModelSet::load(params_.models_dir));
  const std::string who = get_fully_qualified_name() + ": parameter ";
  for (const std::string & d : {params_.detector, params_.baseline_detector}) {
    if (!d.empty() && !models_->has(d)) {
      throw std::invalid_argument(who + "detector '" + d + "' has no model for every class in " +
              params_.models_dir + "/manifest.yaml");
    }
  }
  const std::vector<std::string> known = models_->classes();
  for (const std::string & c : params_.classes) {
    if (std::find(known.begin(), known.end(), c) == known.end()) {
      throw std::invalid_argument(who + "'classes': '" + c + "' is not a class of " + params_.models_dir +
              "/manifest.yaml");
    }
  }
  if (params_.classes.empty()) {params_.classes = known;}

  const mantis::QoS in_qos = mantis::QoS(2).reliable();
  const mantis::QoS out_qos = mantis::QoS(10).reliable();
  detections_pub_ = create_publisher<vision_msgs::msg::Detection2DArray>("/detections", out_qos);
  detections_3d_pub_ = create_publisher<vision_msgs::msg::Detection3DArray>("/detections_3d", out_qos);
  if (!params_.baseline_detector.empty()) {
    baseline_pub_ = create_publisher<vision_msgs::msg::Detection2DArray>("/detections_baseline", out_qos);
  }
  sync_.register_callback([this](const std::shared_ptr<const Image> & image,
    const std::shared_ptr<const Image> & depth, const std::shared_ptr<const PlaneArray> & planes) {
      detect(image, depth, planes);
    });
  // patch_2d reads the image alone: it can run before the scene's depth and planes exist.
  baseline_image_only_ = params_.baseline_detector == "patch_2d";
  image_sub_ = create_subscription<Image>("/camera/image_raw", in_qos,
      [this](std::shared_ptr<const Image> m) {
        if (baseline_image_only_) {
          last_image_ = m;
          baseline_task(m);
        }
        sync_.add<0>(std::move(m));
      });
  depth_sub_ = create_subscription<Image>("/fusion/depth", in_qos,
      [this](std::shared_ptr<const Image> m) {sync_.add<1>(std::move(m));});
  planes_sub_ = create_subscription<PlaneArray>("/fusion/planes", in_qos,
      [this](std::shared_ptr<const PlaneArray> m) {sync_.add<2>(std::move(m));});
  if (models_->needs_scanner_depth(params_.detector) ||
    (!params_.baseline_detector.empty() && models_->needs_scanner_depth(params_.baseline_detector)))
  {
    // The scanner's own depth (where the laser got no return): return features, no-return channel.
    returns_sub_ = create_subscription<Image>("/scanner/depth", in_qos,
        [this](std::shared_ptr<const Image> m) {
          returns_.push_back(m);
          if (returns_.size() > kReturnsKept) {returns_.pop_front();}
          if (awaiting_returns_ &&
          mantis::message_stamp_ns(*awaiting_returns_->image) == mantis::message_stamp_ns(*m))
          {
            const Pending p = *awaiting_returns_;
            awaiting_returns_.reset();
            detect(p.image, p.depth, p.planes);
          }
        });
  }
  info_sub_ = create_subscription<sensor_msgs::msg::CameraInfo>("/camera/camera_info", in_qos,
      [this](std::shared_ptr<const sensor_msgs::msg::CameraInfo> m) {
        info_ = std::move(m);
        if (last_image_) {baseline_task(last_image_);}  // an image that came before the info
        if (pending_) {
          const Pending p = *pending_;
          pending_.reset();
          detect(p.image, p.depth, p.planes);
        }
      });
  std::string class_list;
  for (const std::string & c : params_.classes) {class_list += (class_list.empty() ? "" : ", ") + c;}
  MANTIS_INFO(get_logger(), "models {} (classes: {}), detector {}, baseline {}{}", params_.models_dir,
    class_list, params_.detector,
    params_.baseline_detector.empty() ? std::string("none") : params_.baseline_detector,
    returns_sub_ ? "; scanner depth from /scanner/depth" : "");
  if (baseline_image_only_) {baseline_thread_ = std::thread([this] {baseline_worker();});}
}

DetectorNode::~DetectorNode()
{
  {
    std::lock_guard<std::mutex> lock(baseline_mutex_);
    baseline_stop_ = true;
  }
  baseline_cv_.notify_all();
  if (baseline_thread_.joinable()) {baseline_thread_.join();}
}

uint64_t DetectorNode::baselines_computed() const {return baselines_computed_.load();}

std::shared_ptr<DetectorNode::BaselineTask> DetectorNode::baseline_task(
  const std::shared_ptr<const Image> & image)
{
  std::lock_guard<std::mutex> lock(baseline_mutex_);
  for (const auto & t : baseline_tasks_) {
    if (t->image == image) {return t;}
  }
  if (!baseline_image_only_ || !info_) {return nullptr;}
  auto t = std::make_shared<BaselineTask>();
  t->image = image;
  t->intrinsics = intrinsics_of(*info_);
  baseline_tasks_.push_back(t);
  if (baseline_tasks_.size() > kBaselineTasksKept) {baseline_tasks_.pop_front();}
  baseline_queue_.push_back(t);
  baseline_cv_.notify_one();
  return t;
}

void DetectorNode::baseline_worker()
{
  for (;;) {
    std::shared_ptr<BaselineTask> t;
    {
      std::unique_lock<std::mutex> lock(baseline_mutex_);
      baseline_cv_.wait(lock, [this] {return baseline_stop_ || !baseline_queue_.empty();});
      if (baseline_stop_) {return;}
      t = std::move(baseline_queue_.front());
      baseline_queue_.pop_front();
    }
    try {
      det::SceneInput scene;
      scene.image = scene_image(*t->image);
      if (scene.image.empty()) {
        throw std::invalid_argument("unsupported image encoding '" + t->image->encoding + "'");
      }
      scene.intrinsics = t->intrinsics;
      t->promise.set_value(models_->detect(scene, params_.baseline_detector));
    } catch (const std::exception &) {
      t->promise.set_exception(std::current_exception());  // rethrown by the scene's callback
    }
    ++baselines_computed_;
  }
}

void DetectorNode::detect(const std::shared_ptr<const Image> & image,
  const std::shared_ptr<const Image> & depth_msg, const std::shared_ptr<const PlaneArray> & planes)
{
  if (!info_) {
    // The scanner publishes camera_info after the image; keep the latest scene until it comes.
    MANTIS_INFO(get_logger(), "no /camera/camera_info yet; the scene is processed when it arrives");
    pending_ = Pending{image, depth_msg, planes};
    return;
  }
  if (depth_msg->encoding != "32FC1" || depth_msg->width != image->width ||
    depth_msg->height != image->height)
  {
    MANTIS_ERROR_THROTTLE(get_logger(), 2000,
      "depth must be 32FC1 on the image raster (got {} {}x{} for a {}x{} image); scene skipped",
      depth_msg->encoding, depth_msg->width, depth_msg->height, image->width, image->height);
    return;
  }
  std::shared_ptr<const Image> returns;
  if (returns_sub_) {
    const int64_t stamp = mantis::message_stamp_ns(*image);
    for (const auto & m : returns_) {
      if (mantis::message_stamp_ns(*m) == stamp) {returns = m;}
    }
    if (!returns) {
      // The fusion's topics came first; the scene waits for its /scanner/depth. A scene still
      // waiting from before never got one: it is dropped, and said so.
      if (awaiting_returns_) {
        MANTIS_WARN_THROTTLE(get_logger(), 5000,
          "no /scanner/depth came for the scene of stamp {:.3f} s, scene dropped (the detectors' models read "
          "the scanner's depth: it must be published on /scanner/depth)",
          static_cast<double>(mantis::message_stamp_ns(*awaiting_returns_->image)) * 1e-9);
      }
      awaiting_returns_ = Pending{image, depth_msg, planes};
      return;
    }
    if (returns->encoding != "32FC1" || returns->width != image->width || returns->height != image->height) {
      MANTIS_ERROR_THROTTLE(get_logger(), 2000,
        "/scanner/depth must be 32FC1 on the image raster (got {} {}x{} for a {}x{} image); scene skipped",
        returns->encoding, returns->width, returns->height, image->width, image->height);
      return;
    }
  }
  det::SceneInput scene;
  scene.image = scene_image(*image);
  if (scene.image.empty()) {
    MANTIS_ERROR_THROTTLE(get_logger(), 2000, "unsupported image encoding '{}'; scene skipped",
      image->encoding);
    return;
  }
  scene.depth = wrap(*depth_msg, CV_32FC1);
  if (returns) {scene.scanner_depth = wrap(*returns, CV_32FC1);}
  scene.intrinsics = intrinsics_of(*info_);
  // Support candidates as the detectors were trained (SceneRecord::input): the floor and the
  // horizontal planes, in the fusion's order.
  const double cos_tolerance = std::cos(params_.horizontal_tolerance_deg * M_PI / 180.0);
  for (std::size_t i = 0; i < planes->planes.size(); ++i) {
    const det::Plane p = to_plane(planes->planes[i]);
    const bool is_floor = static_cast<int32_t>(i) == planes->floor_index;
    if (is_floor) {scene.floor = p;}
    if (is_floor || std::abs(p.normal.normalized().dot(up_)) >= cos_tolerance) {scene.planes.push_back(p);}
  }

  const auto keep = [this](std::vector<det::ClassDetection> ds) {
      std::erase_if(ds, [this](const det::ClassDetection & d) {
        return d.probability < params_.min_probability ||
        std::find(params_.classes.begin(), params_.classes.end(), d.class_name) == params_.classes.end();
      });
      return ds;
    };
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<det::ClassDetection> found = keep(models_->detect(scene, params_.detector));
  last_detect_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std_msgs::msg::Header & header = image->header;
  auto out3 = std::make_unique<vision_msgs::msg::Detection3DArray>();
  out3->header = header;
  det::BoxGeometryParams gp;
  gp.depth_band_m = params_.depth_band_m;
  for (size_t i = 0; i < found.size(); ++i) {
    const det::ClassDetection & d = found[i];
    const auto g = det::box_geometry(scene.depth, d.box, scene.intrinsics, gp);
    if (!g) {continue;}
    vision_msgs::msg::Detection3D m;
    m.header = header;
    m.id = std::to_string(i);
    m.results.push_back(hypothesis(d));
    m.bbox.center.position.x = g->center.x();
    m.bbox.center.position.y = g->center.y();
    m.bbox.center.position.z = g->center.z();
    m.bbox.center.orientation.w = 1.0;
    m.bbox.size.x = g->size.x();
    m.bbox.size.y = g->size.y();
    m.bbox.size.z = g->size.z();
    out3->detections.push_back(std::move(m));
  }
  detections_pub_->publish(to_2d(found, header));
  detections_3d_pub_->publish(std::move(out3));
  if (baseline_pub_) {
    // The image-only baseline has usually finished on the worker thread during the sweep.
    const std::shared_ptr<BaselineTask> task = baseline_task(image);
    std::vector<det::ClassDetection> base = task && same_intrinsics(task->intrinsics, scene.intrinsics) ?
      task->result.get() : models_->detect(scene, params_.baseline_detector);
    baseline_pub_->publish(to_2d(keep(std::move(base)), header));
  }
  ++scenes_;
  MANTIS_INFO(get_logger(), "scene {}: {} detection(s) by {} in {:.3f} s", scenes_, found.size(),
    params_.detector, last_detect_s_);
}

}  // namespace mantis_detection

MANTIS_REGISTER_COMPONENT(mantis_detection::DetectorNode)
