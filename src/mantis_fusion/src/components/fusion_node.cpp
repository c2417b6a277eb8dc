// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_fusion/components/fusion_node.hpp"

#include <opencv2/imgproc.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "mantis_container/component.hpp"
#include "mantis_fusion/camera_model.hpp"
#include "mantis_fusion/mrf.hpp"
#include "mantis_fusion/normals.hpp"
#include "mantis_fusion/planes.hpp"
#include "mantis_runtime/logging.hpp"
#include "sensor_msgs/msg/point_field.hpp"

namespace mantis_fusion
{
namespace
{

cv::Mat wrap(const sensor_msgs::msg::Image & img, int type)
{
  return cv::Mat(static_cast<int>(img.height), static_cast<int>(img.width), type,
           const_cast<uint8_t *>(img.data.data()), img.step);
}

std::unique_ptr<sensor_msgs::msg::Image> to_image(const cv::Mat & m, const std::string & encoding,
  const std_msgs::msg::Header & header)
{
  auto out = std::make_unique<sensor_msgs::msg::Image>();
  out->header = header;
  out->height = static_cast<uint32_t>(m.rows);
  out->width = static_cast<uint32_t>(m.cols);
  out->encoding = encoding;
  out->step = static_cast<uint32_t>(m.cols * m.elemSize());
  out->data.resize(out->step * out->height);
  for (int r = 0; r < m.rows; ++r) {
    std::memcpy(out->data.data() + r * out->step, m.ptr(r), out->step);
  }
  return out;
}

/// Minor page faults of the process so far (memory touched for the first time since the allocator
/// took it from the kernel; all threads, so approximate for one callback).
long minor_faults()
{
  struct rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

/// The planes message: coefficients toward the camera, heights above the floor, label image.
std::unique_ptr<mantis_msgs::msg::PlaneArray> planes_message(const std::vector<Plane> & planes,
  const SupportSurfaces & support, const cv::Size & raster, const std_msgs::msg::Header & header)
{
  auto arr = std::make_unique<mantis_msgs::msg::PlaneArray>();
  arr->header = header;
  arr->floor_index = support.floor ? static_cast<int32_t>(*support.floor) : -1;
  cv::Mat labels(raster, CV_16UC1, cv::Scalar(0));
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const Plane & pl = planes[i];
    mantis_msgs::msg::Plane m;
    m.coefficients = {pl.normal.x(), pl.normal.y(), pl.normal.z(), pl.d};
    m.centroid.x = pl.centroid.x();
    m.centroid.y = pl.centroid.y();
    m.centroid.z = pl.centroid.z();
    m.area = pl.area;
    m.inlier_count = static_cast<uint32_t>(pl.inlier_count);
    m.rms_residual = pl.rms_residual;
    m.is_floor = support.floor && *support.floor == i;
    m.height_above_floor = std::nan("");
    if (support.floor) {
      const Plane & floor = planes[*support.floor];
      m.height_above_floor = m.is_floor ? 0.0 : std::abs(floor.signed_distance(pl.centroid));
    }
    labels.setTo(cv::Scalar(static_cast<double>(i + 1)), pl.inliers);
    arr->planes.push_back(std::move(m));
  }
  arr->label_image = *to_image(labels, "16UC1", header);
  return arr;
}

}  // namespace

FusionNode::Params FusionNode::declare_params()
{
  Params p;
  p.input = declare_parameter<std::string>("input", p.input);
  if (p.input != "depth" && p.input != "points") {
    throw std::invalid_argument(get_fully_qualified_name() + ": parameter 'input' must be \"depth\" "
            "(/scanner/depth) or \"points\" (/scanner/points), got '" + p.input + "'");
  }
  p.mrf_budget_s = declare_parameter<double>("mrf.budget_s", p.mrf_budget_s);
  p.mrf_max_cg_iterations = declare_parameter<int64_t>("mrf.max_cg_iterations", p.mrf_max_cg_iterations);
  p.smoothness_weight = declare_parameter<double>("mrf.smoothness_weight", p.smoothness_weight);
  p.mrf_enabled = declare_parameter<bool>("mrf.enabled", p.mrf_enabled);
  p.min_inliers = static_cast<int>(declare_parameter<int64_t>("planes.min_inliers", p.min_inliers));
  p.up_in_camera = declare_parameter<std::vector<double>>("up_in_camera", p.up_in_camera);
  if (p.mrf_budget_s <= 0) {
    throw std::invalid_argument(get_fully_qualified_name() + ": parameter 'mrf.budget_s' must be > 0");
  }
  if (p.mrf_max_cg_iterations < 0) {
    throw std::invalid_argument(get_fully_qualified_name() +
            ": parameter 'mrf.max_cg_iterations' must be >= 0 (0 = time budget)");
  }
  if (p.up_in_camera.size() != 3 ||
    std::hypot(p.up_in_camera[0], p.up_in_camera[1], p.up_in_camera[2]) < 1e-6)
  {
    throw std::invalid_argument(get_fully_qualified_name() +
            ": parameter 'up_in_camera' must be a non-zero 3-vector");
  }
  if (p.min_inliers < 10) {
    throw std::invalid_argument(get_fully_qualified_name() + ": parameter 'planes.min_inliers' must be >= 10");
  }
  return p;
}

FusionNode::FusionNode(const mantis::NodeOptions & options)
: Node("fusion", options), params_(declare_params())
{
  const mantis::QoS qos = mantis::QoS(2);
  depth_pub_ = create_publisher<Image>("/fusion/depth", qos);
  normals_pub_ = create_publisher<Image>("/fusion/normals", qos);
  points_pub_ = create_publisher<sensor_msgs::msg::PointCloud2>("/fusion/points", qos);
  planes_pub_ = create_publisher<mantis_msgs::msg::PlaneArray>("/fusion/planes", qos);
  const bool points = params_.input == "points";
  if (points) {
    cloud_sync_.register_callback([this](const std::shared_ptr<const Image> & image,
      const std::shared_ptr<const PointCloud2> & cloud) {fuse_cloud(image, cloud);});
    image_sub_ = create_subscription<Image>("/camera/image_raw", qos,
        [this](std::shared_ptr<const Image> m) {cloud_sync_.add<0>(std::move(m));});
    cloud_sub_ = create_subscription<PointCloud2>("/scanner/points", qos,
        [this](std::shared_ptr<const PointCloud2> m) {cloud_sync_.add<1>(std::move(m));});
  } else {
    sync_.register_callback([this](const std::shared_ptr<const Image> & image,
      const std::shared_ptr<const Image> & depth) {fuse(image, depth);});
    image_sub_ = create_subscription<Image>("/camera/image_raw", qos,
        [this](std::shared_ptr<const Image> m) {sync_.add<0>(std::move(m));});
    depth_sub_ = create_subscription<Image>("/scanner/depth", qos,
        [this](std::shared_ptr<const Image> m) {sync_.add<1>(std::move(m));});
  }
  info_sub_ = create_subscription<sensor_msgs::msg::CameraInfo>("/camera/camera_info", qos,
      [this](std::shared_ptr<const sensor_msgs::msg::CameraInfo> m) {
        info_ = std::move(m);
        // A pair that completed before the first camera_info (the driver publishes the info after
        // the images) is fused now rather than lost.
        if (pending_fuse_) {
          const auto fuse_pending = std::move(pending_fuse_);
          pending_fuse_ = nullptr;
          fuse_pending();
        }
      });
}

void FusionNode::fuse(const std::shared_ptr<const Image> & image,
  const std::shared_ptr<const Image> & depth_msg)
{
  if (!info_) {
    MANTIS_INFO(get_logger(), "no /camera/camera_info yet; the frame is fused when it arrives");
    pending_fuse_ = [this, image, depth_msg] {fuse(image, depth_msg);};
    return;
  }
  if (depth_msg->encoding != "32FC1" || image->width != depth_msg->width ||
    image->height != depth_msg->height)
  {
    MANTIS_ERROR_THROTTLE(get_logger(), 2000,
      "depth must be 32FC1 on the image raster (got {} {}x{} for a {}x{} image); frame skipped",
      depth_msg->encoding, depth_msg->width, depth_msg->height, image->width, image->height);
    return;
  }
  last_image_.store(image.get());
  last_depth_.store(depth_msg.get());
  fuse_depth(*image, wrap(*depth_msg, CV_32FC1), depth_msg->header);
}

void FusionNode::fuse_cloud(const std::shared_ptr<const Image> & image,
  const std::shared_ptr<const PointCloud2> & cloud)
{
  if (!info_) {
    MANTIS_INFO(get_logger(), "no /camera/camera_info yet; the frame is fused when it arrives");
    pending_fuse_ = [this, image, cloud] {fuse_cloud(image, cloud);};
    return;
  }
  const sensor_msgs::msg::PointField * z = nullptr;
  for (const auto & f : cloud->fields) {
    if (f.name == "z") {z = &f;}
  }
  if (z == nullptr || z->datatype != sensor_msgs::msg::PointField::FLOAT32 || cloud->is_bigendian ||
    cloud->width != image->width || cloud->height != image->height ||
    z->offset + 4 > cloud->point_step || cloud->row_step < cloud->point_step * cloud->width ||
    cloud->data.size() < static_cast<std::size_t>(cloud->row_step) * cloud->height)
  {
    MANTIS_ERROR_THROTTLE(get_logger(), 2000,
      "/scanner/points must be an organised little-endian cloud on the image raster ({}x{}) with a "
      "float32 field 'z' (got {}x{}, point_step {}, {} field(s)); frame skipped",
      image->width, image->height, cloud->width, cloud->height, cloud->point_step, cloud->fields.size());
    return;
  }
  last_image_.store(image.get());
  last_cloud_.store(cloud.get());
  // The z field is the depth image (NaN = no return), read in place row by row.
  cv::Mat depth(static_cast<int>(cloud->height), static_cast<int>(cloud->width), CV_32FC1);
  for (uint32_t r = 0; r < cloud->height; ++r) {
    const uint8_t * src = cloud->data.data() + static_cast<std::size_t>(r) * cloud->row_step + z->offset;
    float * dst = depth.ptr<float>(static_cast<int>(r));
    for (uint32_t c = 0; c < cloud->width; ++c) {
      std::memcpy(dst + c, src + static_cast<std::size_t>(c) * cloud->point_step, 4);
    }
  }
  fuse_depth(*image, depth, cloud->header);
}

void FusionNode::fuse_depth(const Image & image_msg, const cv::Mat & depth, const std_msgs::msg::Header & header)
{
  const Image * image = &image_msg;
  cv::Mat guide;
  if (image->encoding == "rgb8") {
    cv::cvtColor(wrap(*image, CV_8UC3), guide, cv::COLOR_RGB2BGR);
  } else if (image->encoding == "bgr8") {
    guide = wrap(*image, CV_8UC3);
  } else if (image->encoding == "mono8") {
    guide = wrap(*image, CV_8UC1);
  } else {
    MANTIS_ERROR_THROTTLE(get_logger(), 2000, "unsupported image encoding '{}'", image->encoding);
    return;
  }

  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
  const Clock::time_point t0 = Clock::now();
  const long faults0 = minor_faults();
  cv::Mat dense = depth;
  MrfStatus mrf_status;
  if (params_.mrf_enabled) {
    MrfParams mp;
    mp.smoothness_weight = params_.smoothness_weight;
    mp.threads = 1;
    MrfSolver solver(depth, guide, 1, mp);
    // The time budget covers the whole MRF stage: what building the solver took is spent.
    mrf_status = solver.solve(params_.mrf_max_cg_iterations > 0 ?
      MrfBudget::iterations(static_cast<long>(params_.mrf_max_cg_iterations)) :
      MrfBudget::seconds(std::max(0.0, params_.mrf_budget_s - seconds(t0, Clock::now()))));
    dense = solver.depth();
  }
  const Clock::time_point t_mrf = Clock::now();
  PinholeCamera cam;
  cam.fx = info_->k[0];
  cam.fy = info_->k[4];
  cam.cx = info_->k[2];
  cam.cy = info_->k[5];
  const cv::Mat points = depth_to_points(dense, cam);
  const NormalMap normals = compute_normals(points);
  PlaneParams pp;
  pp.min_region_points = params_.min_inliers;
  const std::vector<Plane> planes = extract_planes(points, normals, pp);
  SupportParams sp;
  sp.up = Eigen::Vector3f(static_cast<float>(params_.up_in_camera[0]),
      static_cast<float>(params_.up_in_camera[1]), static_cast<float>(params_.up_in_camera[2])).normalized();
  const SupportSurfaces support = find_support_surfaces(planes, sp);
  const Clock::time_point t_planes = Clock::now();

  // What the detector waits for first (depth, planes); normals and cloud after them.
  depth_pub_->publish(to_image(dense, "32FC1", header));
  planes_pub_->publish(planes_message(planes, support, points.size(), header));
  const Clock::time_point t_published = Clock::now();
  normals_pub_->publish(to_image(normals.normals, "32FC3", header));

  auto cloud = std::make_unique<sensor_msgs::msg::PointCloud2>();
  cloud->header = header;
  cloud->height = static_cast<uint32_t>(points.rows);
  cloud->width = static_cast<uint32_t>(points.cols);
  const char * names[] = {"x", "y", "z", "normal_x", "normal_y", "normal_z"};
  for (uint32_t i = 0; i < 6; ++i) {
    sensor_msgs::msg::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::msg::PointField::FLOAT32;
    f.count = 1;
    cloud->fields.push_back(f);
  }
  cloud->point_step = 24;
  cloud->row_step = cloud->point_step * cloud->width;
  cloud->is_dense = false;
  cloud->data.resize(static_cast<std::size_t>(cloud->row_step) * cloud->height);
  for (int r = 0; r < points.rows; ++r) {
    for (int c = 0; c < points.cols; ++c) {
      float v[6];
      std::memcpy(v, points.ptr<float>(r, c), 12);
      std::memcpy(v + 3, normals.normals.ptr<float>(r, c), 12);
      std::memcpy(cloud->data.data() + (static_cast<std::size_t>(r) * points.cols + c) * 24, v, 24);
    }
  }
  points_pub_->publish(std::move(cloud));
  ++frames_;
  const Clock::time_point t_end = Clock::now();
  MANTIS_INFO(get_logger(), "frame {}: mrf {:.3f} s ({} CG iterations{}), points/normals/planes {:.3f} s, "
    "depth+planes published {:.3f} s, normals+cloud {:.3f} s; total {:.3f} s, {} page faults in the process", frames_,
    seconds(t0, t_mrf), mrf_status.cg_iterations, mrf_status.converged ? ", converged" : "",
    seconds(t_mrf, t_planes), seconds(t_planes, t_published), seconds(t_published, t_end), seconds(t0, t_end),
    minor_faults() - faults0);
}

uint64_t FusionNode::serialization_count() const
{
  return depth_pub_->serialization_count() + normals_pub_->serialization_count() +
         points_pub_->serialization_count() + planes_pub_->serialization_count();
}

}  // namespace mantis_fusion

MANTIS_REGISTER_COMPONENT(mantis_fusion::FusionNode)
