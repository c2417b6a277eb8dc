// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_scanner/components/scanner_driver.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "mantis_container/component.hpp"
#include "mantis_msgs/msg/stripe_frame.hpp"
#include "mantis_msgs/srv/scan.hpp"
#include "mantis_runtime/client.hpp"
#include "mantis_runtime/publisher.hpp"
#include "mantis_runtime/qos.hpp"
#include "mantis_runtime/service.hpp"
#include "mantis_runtime/subscription.hpp"
#include "mantis_scanner/camera_model.hpp"
#include "mantis_scanner/device.hpp"
#include "mantis_scanner/triangulation.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"
#include "sensor_msgs/msg/point_field.hpp"

namespace mantis_scanner
{
namespace
{
using StripeFrame = mantis_msgs::msg::StripeFrame;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// A view of an Image message's pixels (no copy). Throws std::invalid_argument for encodings
/// other than rgb8 / bgr8 / mono8 or a too short buffer.
cv::Mat image_view(const sensor_msgs::msg::Image & img)
{
  int type = 0;
  if (img.encoding == "rgb8" || img.encoding == "bgr8") {
    type = CV_8UC3;
  } else if (img.encoding == "mono8") {
    type = CV_8UC1;
  } else {
    throw std::invalid_argument("stripe frame image encoding '" + img.encoding +
            "' (expected rgb8, bgr8 or mono8)");
  }
  if (img.data.size() < static_cast<size_t>(img.step) * img.height) {
    throw std::invalid_argument("stripe frame image data shorter than step * height");
  }
  return cv::Mat(static_cast<int>(img.height), static_cast<int>(img.width), type,
           const_cast<uint8_t *>(img.data.data()), img.step);
}

sensor_msgs::msg::CameraInfo to_msg(const CameraInfo & c)
{
  sensor_msgs::msg::CameraInfo m;
  m.width = static_cast<uint32_t>(c.width);
  m.height = static_cast<uint32_t>(c.height);
  m.distortion_model = c.distortion_model;
  m.d = c.distortion;
  for (int i = 0; i < 9; ++i) {
    m.k[static_cast<size_t>(i)] = c.camera_matrix(i / 3, i % 3);
    m.r[static_cast<size_t>(i)] = c.rectification(i / 3, i % 3);
  }
  for (int i = 0; i < 12; ++i) {m.p[static_cast<size_t>(i)] = c.projection(i / 4, i % 4);}
  return m;
}

sensor_msgs::msg::PointField field(const std::string & name, uint32_t offset)
{
  sensor_msgs::msg::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = sensor_msgs::msg::PointField::FLOAT32;
  f.count = 1;
  return f;
}

}  // namespace

struct ScannerDriver::State
{
  CameraInfo camera_info;
  StageModel stage;
  std::unique_ptr<CameraModel> camera;
  std::unique_ptr<SweepProcessor> processor;
  bool in_sweep = false;
  uint32_t sweep_id = 0;
  builtin_interfaces::msg::Time sweep_stamp;
  std::unique_ptr<sensor_msgs::msg::Image> ambient;
  double processing_s = 0.0;
  double last_processing_s = 0.0;
  double last_publish_latency_s = 0.0;
  mutable std::mutex mutex;
  std::vector<const void *> addresses;

  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::Image>> depth_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::PointCloud2>> points_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::Image>> image_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::CameraInfo>> info_pub;
  std::shared_ptr<mantis::Subscription<StripeFrame>> frame_sub;
  std::shared_ptr<mantis::Client<mantis_msgs::srv::Scan>> sweep_client;
  std::shared_ptr<mantis::Service<mantis_msgs::srv::Scan>> scan_srv;

  /// Publishes camera_info, then the ambient image, stamped like the sweep's depth that follows
  /// (device "sim": at the start of the sweep, so that image-only work can run during it).
  void publish_camera(const builtin_interfaces::msg::Time & stamp)
  {
    const std::string frame = "camera_optical_frame";
    auto info = std::make_unique<sensor_msgs::msg::CameraInfo>(to_msg(camera_info));
    info->header.stamp = stamp;
    info->header.frame_id = frame;
    info_pub->publish(std::move(info));
    if (ambient) {
      ambient->header.stamp = stamp;
      ambient->header.frame_id = frame;
      image_pub->publish(std::move(ambient));
    }
  }

  /// Publishes depth and cloud of the finished sweep; returns valid pixels.
  size_t publish_result(const builtin_interfaces::msg::Time & stamp)
  {
    const ScanResult & r = processor->result();
    const std::string frame = "camera_optical_frame";
    auto depth = std::make_unique<sensor_msgs::msg::Image>();
    depth->header.stamp = stamp;
    depth->header.frame_id = frame;
    depth->height = static_cast<uint32_t>(r.depth.rows);
    depth->width = static_cast<uint32_t>(r.depth.cols);
    depth->encoding = "32FC1";
    depth->step = depth->width * 4;
    depth->data.resize(static_cast<size_t>(depth->step) * depth->height);
    for (int v = 0; v < r.depth.rows; ++v) {
      std::memcpy(depth->data.data() + static_cast<size_t>(v) * depth->step, r.depth.ptr(v), depth->step);
    }
    auto cloud = std::make_unique<sensor_msgs::msg::PointCloud2>();
    cloud->header = depth->header;
    cloud->height = depth->height;
    cloud->width = depth->width;
    cloud->fields = {field("x", 0), field("y", 4), field("z", 8), field("intensity", 12)};
    cloud->is_bigendian = false;
    cloud->point_step = 16;
    cloud->row_step = cloud->width * 16;
    cloud->is_dense = false;
    cloud->data.resize(static_cast<size_t>(cloud->row_step) * cloud->height);
    for (int v = 0; v < r.cloud.rows; ++v) {
      std::memcpy(cloud->data.data() + static_cast<size_t>(v) * cloud->row_step, r.cloud.ptr(v),
        cloud->row_step);
    }
    depth_pub->publish(std::move(depth));
    points_pub->publish(std::move(cloud));
    return r.valid_pixels();
  }
};

ScannerDriver::Params ScannerDriver::declare_params(mantis::Node & node)
{
  Params p;
  p.camera_info_file = node.declare_parameter<std::string>("camera_info_file",
      MANTIS_SCANNER_CONFIG_DIR "/sim_camera.yaml");
  p.laser_file = node.declare_parameter<std::string>("laser_file", MANTIS_SCANNER_CONFIG_DIR "/sim_laser.yaml");
  p.device = node.declare_parameter("device", p.device);
  p.recorded_folder = node.declare_parameter("recorded_folder", p.recorded_folder);
  p.recorded_degrees_per_number = node.declare_parameter("recorded_degrees_per_number",
      p.recorded_degrees_per_number);
  p.sweep_service = node.declare_parameter("sweep_service", p.sweep_service);
  p.min_contrast = node.declare_parameter("min_contrast", p.min_contrast);
  p.max_width_px = node.declare_parameter("max_width_px", p.max_width_px);
  p.gap_threshold_m = node.declare_parameter("gap_threshold_m", p.gap_threshold_m);
  p.roi_half_width_px = node.declare_parameter<int64_t>("roi_half_width_px", p.roi_half_width_px);
  p.threads = node.declare_parameter<int64_t>("threads", p.threads);
  const std::string who = "ScannerDriver '" + node.get_name() + "': parameter ";
  if (p.device != "sim" && p.device != "recorded") {
    throw std::invalid_argument(who + "device: '" + p.device + "' (expected \"sim\" or \"recorded\")");
  }
  if (p.device == "recorded" && p.recorded_folder.empty()) {
    throw std::invalid_argument(who + "recorded_folder: required for device \"recorded\"");
  }
  if (!(p.recorded_degrees_per_number > 0.0)) {
    throw std::invalid_argument(who + "recorded_degrees_per_number must be > 0");
  }
  if (p.roi_half_width_px < 0) {throw std::invalid_argument(who + "roi_half_width_px must be >= 0");}
  if (p.threads < 1) {throw std::invalid_argument(who + "threads must be >= 1");}
  return p;
}

ScannerDriver::ScannerDriver(const mantis::NodeOptions & options)
: mantis::Node("scanner_driver", options), params_(declare_params(*this)),
  state_(std::make_unique<State>())
{
  State & s = *state_;
  s.camera_info = load_camera_info(params_.camera_info_file);
  s.stage = load_laser_calibration(params_.laser_file);
  s.camera = std::make_unique<CameraModel>(s.camera_info);
  SweepParams sp;
  sp.stripe.min_contrast = params_.min_contrast;
  sp.stripe.max_width_px = params_.max_width_px;
  sp.triangulation.min_contrast = params_.min_contrast;
  sp.triangulation.max_width_px = params_.max_width_px;
  sp.triangulation.gap_threshold_m = params_.gap_threshold_m;
  sp.roi_half_width_px = static_cast<int>(params_.roi_half_width_px);
  sp.threads = static_cast<int>(params_.threads);
  sp.keep_samples = false;
  sp.validate();
  s.processor = std::make_unique<SweepProcessor>(*s.camera, sp);

  const auto qos = mantis::QoS(2).reliable();
  s.depth_pub = create_publisher<sensor_msgs::msg::Image>("/scanner/depth", qos);
  s.points_pub = create_publisher<sensor_msgs::msg::PointCloud2>("/scanner/points", qos);
  s.image_pub = create_publisher<sensor_msgs::msg::Image>("/camera/image_raw", qos);
  s.info_pub = create_publisher<sensor_msgs::msg::CameraInfo>("/camera/camera_info", qos);

  if (params_.device == "sim") {
    s.frame_sub = create_subscription<StripeFrame>("/scanner/stripe_frames", mantis::QoS(64).reliable(),
        [this](std::shared_ptr<const StripeFrame> f) {
          State & st = *state_;
          {
            std::lock_guard<std::mutex> lock(st.mutex);
            if (!f->laser_on || !st.in_sweep || f->sweep_id != st.sweep_id) {
              if (f->laser_on && (!st.in_sweep || f->sweep_id != st.sweep_id)) {
                MANTIS_WARN_THROTTLE(get_logger(), 1000,
                "laser frame of sweep {} without its ambient frame: ignored", f->sweep_id);
                return;
              }
              st.addresses.clear();
            }
            st.addresses.push_back(f.get());
          }
          const cv::Mat img = image_view(f->image);
          if (!f->laser_on) {
            st.processor->extractor().set_ambient(img);
            st.processor->start_sweep();
            st.in_sweep = true;
            st.sweep_id = f->sweep_id;
            st.sweep_stamp = f->header.stamp;
            st.processing_s = 0.0;
            st.ambient = std::make_unique<sensor_msgs::msg::Image>(f->image);
            // The camera image is known now; its consumers (the 2-D detector) need not wait for
            // the sweep. Same stamp and frame as the depth at the end of the sweep.
            st.publish_camera(st.sweep_stamp);
            return;
          }
          const auto t0 = Clock::now();
          // A stage model fitted against encoder ticks (fit_stage_model) is indexed by ticks.
          const bool by_ticks = st.stage.rotating && st.stage.encoder_scale_rad_per_tick != 0.0;
          st.processor->add_frame(img, by_ticks ?
          st.stage.plane_at_ticks(static_cast<double>(f->encoder_ticks)) :
          st.stage.plane_at_angle(f->stage_angle));
          st.processing_s += seconds_since(t0);
          if (f->frame_index + 1 >= f->frame_count) {
            const auto t1 = Clock::now();
            const size_t points = st.publish_result(st.sweep_stamp);
            st.last_publish_latency_s = seconds_since(t1);
            st.last_processing_s = st.processing_s;
            st.in_sweep = false;
            MANTIS_INFO(get_logger(), "sweep {}: {} frames, {} points, processing {:.3f} s, publish {:.4f} s",
            f->sweep_id, f->frame_count, points, st.processing_s, st.last_publish_latency_s);
          }
        });
    s.sweep_client = create_client<mantis_msgs::srv::Scan>(params_.sweep_service);
  }

  s.scan_srv = create_service<mantis_msgs::srv::Scan>("~/scan",
      [this](const mantis_msgs::srv::Scan::Request & req, mantis_msgs::srv::Scan::Response & res) {
        State & st = *state_;
        if (params_.device == "sim") {
          if (!st.sweep_client->service_is_ready()) {
            res.success = false;
            res.message = "sweep service " + params_.sweep_service + " is not available";
            return;
          }
          st.sweep_client->async_send_request(req,
          [this](mantis::Client<mantis_msgs::srv::Scan>::SharedFuture fut) {
            const auto r = fut.get();
            if (!r->success) {
              MANTIS_ERROR(get_logger(), "sweep refused by {}: {}", params_.sweep_service, r->message);
            }
          });
          res.success = true;
          res.message = "sweep requested from " + params_.sweep_service +
          "; result on /scanner/depth and /scanner/points";
          return;
        }
        const auto t0 = Clock::now();
        RecordedFramesDevice::Options o;
        o.folder = params_.recorded_folder;
        o.degrees_per_number = params_.recorded_degrees_per_number;
        try {
          RecordedFramesDevice dev(o, st.camera_info);
          dev.start_sweep();
          st.processor->start_sweep();
          int n = 0;
          while (auto f = dev.next_frame()) {
            st.processor->add_frame(f->image, st.stage, f->stage_angle_rad);
            ++n;
          }
          ++st.sweep_id;
          const builtin_interfaces::msg::Time stamp = now().to_msg();
          const size_t points = st.publish_result(stamp);
          st.publish_camera(stamp);
          res.success = true;
          res.sweep_id = st.sweep_id;
          res.points = static_cast<uint32_t>(points);
          res.processing_time = seconds_since(t0);
          res.message = std::to_string(n) + " frames from " + o.folder;
        } catch (const std::exception & e) {
          res.success = false;
          res.message = e.what();
        }
      });
}

ScannerDriver::~ScannerDriver() = default;

std::vector<const void *> ScannerDriver::received_frame_addresses() const
{
  std::lock_guard<std::mutex> lock(state_->mutex);
  return state_->addresses;
}

double ScannerDriver::last_processing_s() const {return state_->last_processing_s;}
double ScannerDriver::last_publish_latency_s() const {return state_->last_publish_latency_s;}

}  // namespace mantis_scanner

MANTIS_REGISTER_COMPONENT(mantis_scanner::ScannerDriver)
