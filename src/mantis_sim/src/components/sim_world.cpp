// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_sim/components/sim_world.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <stdexcept>

#include "diagnostic_msgs/msg/diagnostic_array.hpp"
#include "geometry_msgs/msg/twist.hpp"
#include "mantis_container/component.hpp"
#include "mantis_msgs/msg/stripe_frame.hpp"
#include "mantis_msgs/msg/sweep_info.hpp"
#include "mantis_msgs/srv/scan.hpp"
#include "mantis_runtime/publisher.hpp"
#include "mantis_runtime/qos.hpp"
#include "mantis_runtime/service.hpp"
#include "mantis_runtime/subscription.hpp"
#include "mantis_runtime/timer.hpp"
#include "mantis_sim/base.hpp"
#include "mantis_sim/camera.hpp"
#include "mantis_sim/laser_scanner.hpp"
#include "mantis_sim/lidar.hpp"
#include "mantis_sim/renderer.hpp"
#include "mantis_sim/sim_dynamics.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "nav_msgs/msg/odometry.hpp"
#include "rosgraph_msgs/msg/clock.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/joint_state.hpp"
#include "sensor_msgs/msg/laser_scan.hpp"
#include "std_srvs/srv/trigger.hpp"
#include "tf2_msgs/msg/tf_message.hpp"
#include "trajectory_msgs/msg/joint_trajectory.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "mantis_sim/objects.hpp"

namespace mantis_sim
{

std::string default_world_path()
{
  for (const char * dir : {MANTIS_SIM_INSTALLED_WORLDS_DIR, MANTIS_SIM_SOURCE_WORLDS_DIR}) {
    const std::filesystem::path p = std::filesystem::path(dir) / "office4.yaml";
    if (std::filesystem::exists(p)) {return p.string();}
  }
  return std::string(MANTIS_SIM_INSTALLED_WORLDS_DIR) + "/office4.yaml";
}

std::string default_robot_urdf_path()
{
  for (const char * dir : {MANTIS_SIM_INSTALLED_ROBOT_DIR, MANTIS_SIM_SOURCE_ROBOT_DIR}) {
    const std::filesystem::path p = std::filesystem::path(dir) / "mantis.urdf";
    if (std::filesystem::exists(p)) {return p.string();}
  }
  return std::string(MANTIS_SIM_INSTALLED_ROBOT_DIR) + "/mantis.urdf";
}

namespace
{
using StripeFrame = mantis_msgs::msg::StripeFrame;
using SweepInfo = mantis_msgs::msg::SweepInfo;

constexpr double kFramePeriod = 0.01;

geometry_msgs::msg::Transform to_msg(const Eigen::Isometry3d & T)
{
  geometry_msgs::msg::Transform t;
  t.translation.x = T.translation().x();
  t.translation.y = T.translation().y();
  t.translation.z = T.translation().z();
  const Eigen::Quaterniond q(T.rotation());
  t.rotation.x = q.x();
  t.rotation.y = q.y();
  t.rotation.z = q.z();
  t.rotation.w = q.w();
  return t;
}

geometry_msgs::msg::TransformStamped stamped(const Eigen::Isometry3d & T, const std::string & parent,
  const std::string & child, const builtin_interfaces::msg::Time & stamp)
{
  geometry_msgs::msg::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform = to_msg(T);
  return t;
}

/// camera_link (x forward, y left, z up) -> camera_optical_frame (z forward, x right, y down).
Eigen::Isometry3d T_link_optical()
{
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

sensor_msgs::msg::Image to_image(const cv::Mat & rgb, const builtin_interfaces::msg::Time & stamp)
{
  sensor_msgs::msg::Image img;
  img.header.stamp = stamp;
  img.header.frame_id = "camera_optical_frame";
  img.height = static_cast<uint32_t>(rgb.rows);
  img.width = static_cast<uint32_t>(rgb.cols);
  img.encoding = "rgb8";
  img.step = static_cast<uint32_t>(rgb.cols * 3);
  img.data.resize(static_cast<size_t>(img.step) * img.height);
  for (int v = 0; v < rgb.rows; ++v) {
    std::memcpy(img.data.data() + static_cast<size_t>(v) * img.step, rgb.ptr(v), img.step);
  }
  return img;
}

sensor_msgs::msg::CameraInfo to_camera_info(const CameraIntrinsics & K,
  const builtin_interfaces::msg::Time & stamp)
{
  sensor_msgs::msg::CameraInfo ci;
  ci.header.stamp = stamp;
  ci.header.frame_id = "camera_optical_frame";
  ci.width = static_cast<uint32_t>(K.width);
  ci.height = static_cast<uint32_t>(K.height);
  ci.distortion_model = "plumb_bob";
  ci.d.assign(K.distortion.begin(), K.distortion.end());
  ci.k = {K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1};
  ci.r = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  ci.p = {K.fx, 0, K.cx, 0, 0, K.fy, K.cy, 0, 0, 0, 1, 0};
  return ci;
}

/// Appends "key: value" pairs (numbers as text) to a diagnostic status.
void add_values(diagnostic_msgs::msg::DiagnosticStatus & st,
  std::initializer_list<std::pair<const char *, double>> values)
{
  for (const auto & [key, value] : values) {
    diagnostic_msgs::msg::KeyValue kv;
    kv.key = key;
    kv.value = std::to_string(value);
    st.values.push_back(std::move(kv));
  }
}

}  // namespace

struct SimWorld::State
{
  World world;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<SimDynamics> dyn;  ///< base, doors, arm and their contacts
  bool had_contacts = false;
  BaseParams base_params;
  LidarParams lidar_params;
  CameraIntrinsics intrinsics;
  CameraMount mount;
  Pose2D odom_origin;  ///< map pose where odometry was last anchored (reporting only)
  Twist2D cmd;
  int64_t step_index = 0;
  int64_t lidar_every = 5;
  int64_t camera_every = 0;
  uint64_t scan_index = 0;

  // sweep in progress
  std::unique_ptr<LaserSweep> sweep;
  int next_frame = -1;  ///< -1 = ambient frame next
  uint32_t sweep_id = 0;
  int64_t sweep_start_ns = 0;
  mutable std::mutex addresses_mutex;
  std::vector<const void *> addresses;

  std::shared_ptr<mantis::Publisher<rosgraph_msgs::msg::Clock>> clock_pub;
  std::shared_ptr<mantis::Publisher<tf2_msgs::msg::TFMessage>> tf_pub;
  std::shared_ptr<mantis::Publisher<tf2_msgs::msg::TFMessage>> tf_static_pub;
  std::shared_ptr<mantis::Publisher<nav_msgs::msg::Odometry>> odom_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::LaserScan>> scan_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::JointState>> joint_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::Image>> image_pub;
  std::shared_ptr<mantis::Publisher<sensor_msgs::msg::CameraInfo>> info_pub;
  std::shared_ptr<mantis::Publisher<StripeFrame>> frame_pub;
  std::shared_ptr<mantis::Publisher<SweepInfo>> sweep_info_pub;
  std::shared_ptr<mantis::Publisher<vision_msgs::msg::Detection2DArray>> truth_pub;
  std::shared_ptr<mantis::Publisher<diagnostic_msgs::msg::DiagnosticArray>> contacts_pub;
  std::shared_ptr<mantis::Publisher<diagnostic_msgs::msg::DiagnosticArray>> doors_pub;
  std::shared_ptr<mantis::Subscription<geometry_msgs::msg::Twist>> cmd_sub;
  std::shared_ptr<mantis::Subscription<trajectory_msgs::msg::JointTrajectory>> trajectory_sub;
  std::shared_ptr<mantis::Service<std_srvs::srv::Trigger>> teleport_srv;
  std::shared_ptr<mantis::Service<mantis_msgs::srv::Scan>> sweep_srv;
  std::shared_ptr<mantis::TimerBase> step_timer;
  std::shared_ptr<mantis::TimerBase> frame_timer;

  builtin_interfaces::msg::Time stamp(double rate_hz) const
  {
    return mantis::Time(static_cast<int64_t>(std::llround(static_cast<double>(step_index) * 1e9 /
             rate_hz))).to_msg();
  }
};

SimWorld::Params SimWorld::declare_params(mantis::Node & node)
{
  Params p;
  p.world = node.declare_parameter<std::string>("world", "");
  p.robot_urdf = node.declare_parameter<std::string>("robot_urdf", "");
  p.rate_hz = node.declare_parameter("rate_hz", p.rate_hz);
  p.real_time_factor = node.declare_parameter("real_time_factor", p.real_time_factor);
  p.seed = node.declare_parameter<int64_t>("seed", p.seed);
  p.start_x = node.declare_parameter("start_x", p.start_x);
  p.start_y = node.declare_parameter("start_y", p.start_y);
  p.start_yaw = node.declare_parameter("start_yaw", p.start_yaw);
  p.use_desk_start = node.declare_parameter("use_desk_start", p.use_desk_start);
  p.teleport_desk = node.declare_parameter<int64_t>("teleport_desk", p.teleport_desk);
  p.teleport_pose = node.declare_parameter<int64_t>("teleport_pose", p.teleport_pose);
  p.sweep_frames = node.declare_parameter<int64_t>("sweep_frames", p.sweep_frames);
  p.render_threads = node.declare_parameter<int64_t>("render_threads", p.render_threads);
  p.camera_rate_hz = node.declare_parameter("camera_rate_hz", p.camera_rate_hz);
  p.lidar_rate_hz = node.declare_parameter("lidar_rate_hz", p.lidar_rate_hz);
  p.publish_map_tf = node.declare_parameter("publish_map_tf", p.publish_map_tf);
  const std::string who = "SimWorld '" + node.get_name() + "': parameter ";
  if (p.world.empty()) {p.world = default_world_path();}
  if (p.robot_urdf.empty()) {p.robot_urdf = default_robot_urdf_path();}
  if (!std::filesystem::exists(p.robot_urdf)) {
    throw std::invalid_argument(who + "robot_urdf: file '" + p.robot_urdf + "' does not exist");
  }
  if (!std::filesystem::exists(p.world)) {
    throw std::invalid_argument(who + "world: file '" + p.world + "' does not exist");
  }
  if (!(p.rate_hz > 0.0 && p.rate_hz <= 10000.0)) {
    throw std::invalid_argument(who + "rate_hz must be in (0, 10000], got " + std::to_string(p.rate_hz));
  }
  if (!(p.real_time_factor > 0.0)) {
    throw std::invalid_argument(who + "real_time_factor must be > 0, got " +
            std::to_string(p.real_time_factor));
  }
  if (p.seed < 0) {throw std::invalid_argument(who + "seed must be >= 0");}
  if (p.sweep_frames < 2) {throw std::invalid_argument(who + "sweep_frames must be >= 2");}
  if (p.render_threads < 1) {throw std::invalid_argument(who + "render_threads must be >= 1");}
  if (p.camera_rate_hz < 0.0 || p.lidar_rate_hz < 0.0) {
    throw std::invalid_argument(who + "camera_rate_hz and lidar_rate_hz must be >= 0");
  }
  if (!std::isfinite(p.start_x) || !std::isfinite(p.start_y) || !std::isfinite(p.start_yaw)) {
    throw std::invalid_argument(who + "start_x/start_y/start_yaw must be finite");
  }
  return p;
}

SimWorld::SimWorld(const mantis::NodeOptions & options)
: mantis::Node("sim_world", options), params_(declare_params(*this)), state_(std::make_unique<State>())
{
  State & s = *state_;
  s.world = load_world(params_.world);
  s.renderer = std::make_unique<Renderer>(s.world, static_cast<int>(params_.render_threads));
  s.base_params.seed = static_cast<uint32_t>(params_.seed);
  s.lidar_params.seed = static_cast<uint32_t>(params_.seed);
  Pose2D start{params_.start_x, params_.start_y, params_.start_yaw};
  if (params_.use_desk_start) {
    if (s.world.annotations.desks.empty() || s.world.annotations.desks.front().scan_poses.empty()) {
      throw std::invalid_argument("SimWorld: parameter use_desk_start: world '" + params_.world +
              "' annotates no desk scan pose");
    }
    start = s.world.annotations.desks.front().scan_poses.front();
  }
  s.dyn = std::make_unique<SimDynamics>(s.world, s.base_params, start, ArmModel::from_urdf_file(params_.robot_urdf));
  s.odom_origin = start;
  s.lidar_every = params_.lidar_rate_hz > 0 ?
    std::max<int64_t>(1, std::llround(params_.rate_hz / params_.lidar_rate_hz)) : 0;
  s.camera_every = params_.camera_rate_hz > 0 ?
    std::max<int64_t>(1, std::llround(params_.rate_hz / params_.camera_rate_hz)) : 0;

  const auto reliable = [](size_t depth) {return mantis::QoS(depth).reliable();};
  s.clock_pub = create_publisher<rosgraph_msgs::msg::Clock>("/clock", mantis::ClockQoS());
  s.tf_pub = create_publisher<tf2_msgs::msg::TFMessage>("/tf", reliable(100));
  s.tf_static_pub = create_publisher<tf2_msgs::msg::TFMessage>("/tf_static",
      mantis::QoS(1).reliable().transient_local());
  s.odom_pub = create_publisher<nav_msgs::msg::Odometry>("/odom", reliable(10));
  s.scan_pub = create_publisher<sensor_msgs::msg::LaserScan>("/scan", mantis::SensorDataQoS());
  s.joint_pub = create_publisher<sensor_msgs::msg::JointState>("/joint_states", reliable(10));
  if (s.camera_every > 0) {
    s.image_pub = create_publisher<sensor_msgs::msg::Image>("/camera/image_raw", mantis::SensorDataQoS());
    s.info_pub = create_publisher<sensor_msgs::msg::CameraInfo>("/camera/camera_info",
        mantis::SensorDataQoS());
  }
  s.frame_pub = create_publisher<StripeFrame>("/scanner/stripe_frames", reliable(64));
  s.sweep_info_pub = create_publisher<SweepInfo>("/scanner/sweep_info", reliable(10));
  s.truth_pub = create_publisher<vision_msgs::msg::Detection2DArray>("/sim/ground_truth", reliable(10));

  // Static frames.
  {
    tf2_msgs::msg::TFMessage tf;
    const auto t0 = s.stamp(params_.rate_hz);
    const Eigen::Isometry3d T_base_optical = s.mount.T_base_camera();
    const Eigen::Isometry3d T_base_link = T_base_optical * T_link_optical().inverse();
    Eigen::Isometry3d T_optical_stage = Eigen::Isometry3d::Identity();
    T_optical_stage.translation() = LaserScannerParams{}.nominal.origin;
    tf.transforms.push_back(stamped(T_base_link, "base_link", "camera_link", t0));
    tf.transforms.push_back(stamped(T_link_optical(), "camera_link", "camera_optical_frame", t0));
    tf.transforms.push_back(stamped(T_base_optical * T_optical_stage, "base_link", "laser_stage", t0));
    Eigen::Isometry3d T_base_laser = Eigen::Isometry3d::Identity();
    T_base_laser.translation() = Eigen::Vector3d(s.lidar_params.x, s.lidar_params.y, s.lidar_params.z);
    tf.transforms.push_back(stamped(T_base_laser, "base_link", "laser_link", t0));
    s.tf_static_pub->publish(tf);
  }

  s.contacts_pub = create_publisher<diagnostic_msgs::msg::DiagnosticArray>("/sim/contacts", reliable(10));
  s.doors_pub = create_publisher<diagnostic_msgs::msg::DiagnosticArray>("/sim/door_states", reliable(10));
  s.trajectory_sub = create_subscription<trajectory_msgs::msg::JointTrajectory>("/arm/joint_trajectory",
      mantis::QoS(10).reliable(), [this](const trajectory_msgs::msg::JointTrajectory & msg) {
        ArmTrajectory tr;
        tr.joint_names = msg.joint_names;
        for (const auto & pt : msg.points) {
          tr.points.push_back({pt.positions, pt.time_from_start.sec + 1e-9 * pt.time_from_start.nanosec});
        }
        try {
          state_->dyn->arm().set_trajectory(tr);
        } catch (const std::invalid_argument & e) {
          MANTIS_ERROR(get_logger(), "/arm/joint_trajectory rejected: {}", e.what());
          return;
        }
        if (state_->dyn->arm().clamped_points() > 0) {
          MANTIS_WARN(get_logger(), "/arm/joint_trajectory: {} point(s) clamped to the joint limits",
            state_->dyn->arm().clamped_points());
        }
      });
  s.cmd_sub = create_subscription<geometry_msgs::msg::Twist>("/cmd_vel", mantis::QoS(10).reliable(),
      [this](const geometry_msgs::msg::Twist & t) {
        state_->cmd.linear = t.linear.x;
        state_->cmd.angular = t.angular.z;
      });

  s.teleport_srv = create_service<std_srvs::srv::Trigger>("~/teleport",
      [this](const std_srvs::srv::Trigger::Request &, std_srvs::srv::Trigger::Response & res) {
        State & st = *state_;
        const int64_t desk = get_parameter("teleport_desk").value.get<int64_t>();
        const int64_t pose = get_parameter("teleport_pose").value.get<int64_t>();
        const auto & desks = st.world.annotations.desks;
        if (desk < 0 || static_cast<size_t>(desk) >= desks.size() || pose < 0 ||
        static_cast<size_t>(pose) >= desks[static_cast<size_t>(desk)].scan_poses.size())
        {
          res.success = false;
          res.message = "teleport_desk " + std::to_string(desk) + " / teleport_pose " +
          std::to_string(pose) + " is not an annotated scan pose (" + std::to_string(desks.size()) +
          " desks)";
          return;
        }
        const Pose2D p = desks[static_cast<size_t>(desk)].scan_poses[static_cast<size_t>(pose)];
        if (!st.dyn->base().is_free(p)) {
          res.success = false;
          res.message = "scan pose of desk " + desks[static_cast<size_t>(desk)].desk + " is not free";
          return;
        }
        st.dyn->reset_base(p);
        st.odom_origin = p;
        st.cmd = {};
        res.success = true;
        res.message = "at desk " + desks[static_cast<size_t>(desk)].desk + " pose (" +
        std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.yaw) + ")";
      });

  s.sweep_srv = create_service<mantis_msgs::srv::Scan>("~/sweep",
      [this](const mantis_msgs::srv::Scan::Request & req, mantis_msgs::srv::Scan::Response & res) {
        State & st = *state_;
        if (st.sweep) {
          res.success = false;
          res.message = "sweep " + std::to_string(st.sweep_id) + " is still running";
          res.sweep_id = st.sweep_id;
          return;
        }
        const auto t0 = std::chrono::steady_clock::now();
        LaserScannerParams lp;
        lp.frames = req.frame_count > 0 ? static_cast<int>(req.frame_count) :
        static_cast<int>(params_.sweep_frames);
        if (req.start_angle != 0.0 || req.end_angle != 0.0) {
          lp.sweep_center = 0.5 * (req.start_angle + req.end_angle);
          lp.sweep_range = req.end_angle - req.start_angle;
        }
        lp.threads = static_cast<int>(params_.render_threads);
        lp.seed = static_cast<uint64_t>(params_.seed) + st.sweep_id + 1;
        try {
          lp.validate();
        } catch (const std::invalid_argument & e) {
          res.success = false;
          res.message = e.what();
          return;
        }
        const Pose2D & p = st.dyn->base().pose();
        const Eigen::Isometry3d T_world_camera = base_pose_to_isometry(p.x, p.y, p.yaw) *
        st.mount.T_base_camera();
        st.sweep = std::make_unique<LaserSweep>(*st.renderer, st.intrinsics, T_world_camera, lp);
        ++st.sweep_id;
        st.next_frame = -1;
        st.sweep_start_ns = mantis::Time(st.stamp(params_.rate_hz)).nanoseconds();
        {
          std::lock_guard<std::mutex> lock(st.addresses_mutex);
          st.addresses.clear();
        }
        publish_ground_truth();
        res.success = true;
        res.sweep_id = st.sweep_id;
        res.processing_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        res.message = "sweep " + std::to_string(st.sweep_id) + " rendering " +
        std::to_string(lp.frames) + " frames";
        MANTIS_INFO(get_logger(), "{} (setup {:.2f} s)", res.message, res.processing_time);
      });

  const auto wall_period = [&](double sim_period) {
      return std::chrono::nanoseconds(static_cast<int64_t>(sim_period / params_.real_time_factor * 1e9));
    };
  s.step_timer = create_wall_timer(wall_period(1.0 / params_.rate_hz), [this] {step();});
  s.frame_timer = create_wall_timer(wall_period(kFramePeriod), [this] {publish_frame();});
}

SimWorld::~SimWorld()
{
  // No more ticks once destruction starts (the executor should have removed the node already).
  state_->step_timer->cancel();
  state_->frame_timer->cancel();
}

std::vector<const void *> SimWorld::published_frame_addresses() const
{
  std::lock_guard<std::mutex> lock(state_->addresses_mutex);
  return state_->addresses;
}

std::vector<double> SimWorld::true_pose() const
{
  const Pose2D & p = state_->dyn->base().pose();
  return {p.x, p.y, p.yaw};
}

void SimWorld::step()
{
  State & s = *state_;
  const double dt = 1.0 / params_.rate_hz;
  const SimStepReport r = s.dyn->step(s.cmd, dt);
  for (const size_t i : r.changed_doors) {
    // Only moved doors touch the scene, so closed doors leave images byte-identical.
    const Door & d = s.world.doors[i];
    const Door & shown = s.renderer->world().doors[i];
    if (shown.open_angle != d.open_angle) {s.renderer->set_door_angle(i, d.open_angle);}
    if (shown.lever_angle != d.lever_angle) {s.renderer->set_door_lever(i, d.lever_angle);}
  }
  ++s.step_index;
  const auto stamp = s.stamp(params_.rate_hz);

  rosgraph_msgs::msg::Clock clock;
  clock.clock = stamp;
  s.clock_pub->publish(clock);

  const Odometry & o = s.dyn->base().odometry();
  const Eigen::Isometry3d T_odom_base = base_pose_to_isometry(o.pose.x, o.pose.y, o.pose.yaw);
  tf2_msgs::msg::TFMessage tf;
  tf.transforms.push_back(stamped(T_odom_base, "odom", "base_link", stamp));
  if (params_.publish_map_tf) {
    const Pose2D & truth = s.dyn->base().pose();
    const Eigen::Isometry3d T_map_base = base_pose_to_isometry(truth.x, truth.y, truth.yaw);
    tf.transforms.push_back(stamped(T_map_base * T_odom_base.inverse(), "map", "odom", stamp));
  }
  // Arm links from forward kinematics (flat: base_link -> each link of the chain).
  for (const auto & [link, T_base_link] : s.dyn->arm_model().link_poses(s.dyn->arm().positions())) {
    if (link != s.dyn->arm_model().root_link()) {
      tf.transforms.push_back(stamped(T_base_link, s.dyn->arm_model().root_link(), link, stamp));
    }
  }
  s.tf_pub->publish(tf);

  auto odom = std::make_unique<nav_msgs::msg::Odometry>();
  odom->header.stamp = stamp;
  odom->header.frame_id = "odom";
  odom->child_frame_id = "base_link";
  const auto t = to_msg(T_odom_base);
  odom->pose.pose.position.x = t.translation.x;
  odom->pose.pose.position.y = t.translation.y;
  odom->pose.pose.orientation = t.rotation;
  odom->twist.twist.linear.x = o.twist.linear;
  odom->twist.twist.angular.z = o.twist.angular;
  s.odom_pub->publish(std::move(odom));

  auto js = std::make_unique<sensor_msgs::msg::JointState>();
  js->header.stamp = stamp;
  js->name = {"left_wheel_joint", "right_wheel_joint"};
  js->position = {o.left_wheel, o.right_wheel};
  const double half_track = s.base_params.wheel_separation / 2;
  js->velocity = {(o.twist.linear - o.twist.angular * half_track) / s.base_params.wheel_radius,
    (o.twist.linear + o.twist.angular * half_track) / s.base_params.wheel_radius};
  const ArmController & arm = s.dyn->arm();
  for (size_t i = 0; i < arm.positions().size(); ++i) {
    js->name.push_back(arm.model().joints()[i].name);
    js->position.push_back(arm.positions()[i]);
    js->velocity.push_back(arm.velocities()[i]);
  }
  s.joint_pub->publish(std::move(js));

  if (!r.contacts.empty() || s.had_contacts) {
    // One status per contact; an empty array once when the last contact ends.
    auto contacts = std::make_unique<diagnostic_msgs::msg::DiagnosticArray>();
    contacts->header.stamp = stamp;
    contacts->header.frame_id = "map";
    for (const SimContact & c : r.contacts) {
      diagnostic_msgs::msg::DiagnosticStatus st;
      st.level = diagnostic_msgs::msg::DiagnosticStatus::WARN;
      st.name = c.body;
      st.hardware_id = c.obstacle_id;
      st.message = c.obstacle_kind;
      add_values(st, {{"x", c.position.x()}, {"y", c.position.y()}, {"z", c.position.z()},
        {"depth", c.penetration_depth}});
      contacts->status.push_back(std::move(st));
    }
    s.contacts_pub->publish(std::move(contacts));
    s.had_contacts = !r.contacts.empty();
  }
  const int64_t doors_every = std::max<int64_t>(1, std::llround(params_.rate_hz / 10.0));
  if (!s.world.doors.empty() && (s.step_index % doors_every == 0 || !r.changed_doors.empty())) {
    auto doors = std::make_unique<diagnostic_msgs::msg::DiagnosticArray>();
    doors->header.stamp = stamp;
    doors->header.frame_id = "map";
    for (size_t i = 0; i < s.world.doors.size(); ++i) {
      const DoorState ds = s.dyn->doors().state(i);
      diagnostic_msgs::msg::DiagnosticStatus st;
      st.name = s.world.doors[i].id;
      st.message = ds.locked ? "locked" : ds.latched ? "latched" : "unlatched";
      add_values(st, {{"open_angle", ds.angle}, {"velocity", ds.velocity}, {"lever_angle", ds.lever_angle},
        {"latched", ds.latched ? 1.0 : 0.0}, {"locked", ds.locked ? 1.0 : 0.0}, {"held", ds.held ? 1.0 : 0.0}});
      doors->status.push_back(std::move(st));
    }
    s.doors_pub->publish(std::move(doors));
  }

  if (s.lidar_every > 0 && s.step_index % s.lidar_every == 0) {
    const LaserScan2D l = simulate_lidar(*s.renderer, s.dyn->base().pose(), s.lidar_params, s.scan_index++);
    auto scan = std::make_unique<sensor_msgs::msg::LaserScan>();
    scan->header.stamp = stamp;
    scan->header.frame_id = "laser_link";
    scan->angle_min = static_cast<float>(l.angle_min);
    scan->angle_max = static_cast<float>(l.angle_max);
    scan->angle_increment = static_cast<float>(l.angle_increment);
    scan->scan_time = static_cast<float>(1.0 / params_.lidar_rate_hz);
    scan->range_min = static_cast<float>(l.range_min);
    scan->range_max = static_cast<float>(l.range_max);
    scan->ranges = l.ranges;
    scan->intensities = l.intensities;
    s.scan_pub->publish(std::move(scan));
  }
  if (s.camera_every > 0 && s.step_index % s.camera_every == 0) {
    const Pose2D & p = s.dyn->base().pose();
    const RenderResult rr = s.renderer->render(s.intrinsics,
        base_pose_to_isometry(p.x, p.y, p.yaw) * s.mount.T_base_camera());
    s.image_pub->publish(std::make_unique<sensor_msgs::msg::Image>(to_image(rr.rgb, stamp)));
    s.info_pub->publish(std::make_unique<sensor_msgs::msg::CameraInfo>(to_camera_info(s.intrinsics, stamp)));
  }
}

void SimWorld::publish_ground_truth()
{
  State & s = *state_;
  auto msg = std::make_unique<vision_msgs::msg::Detection2DArray>();
  msg->header.stamp = mantis::Time(s.sweep_start_ns).to_msg();
  msg->header.frame_id = "camera_optical_frame";
  for (const ObjectBox & b : s.sweep->ambient_render().boxes) {
    if (b.visible_pixels <= 0 || b.box.area() <= 0) {continue;}
    vision_msgs::msg::Detection2D d;
    d.header = msg->header;
    d.id = b.object_id;
    d.bbox.center.position.x = b.box.x + 0.5 * b.box.width;
    d.bbox.center.position.y = b.box.y + 0.5 * b.box.height;
    d.bbox.size_x = b.box.width;
    d.bbox.size_y = b.box.height;
    vision_msgs::msg::ObjectHypothesisWithPose h;
    h.hypothesis.class_id = class_name(b.class_id);
    h.hypothesis.score = b.visible_fraction;
    if (b.instance >= 1 && static_cast<size_t>(b.instance) <= s.world.objects.size()) {
      const Eigen::Vector3d & p = s.world.objects[static_cast<size_t>(b.instance - 1)].pose.position;
      h.pose.pose.position.x = p.x();
      h.pose.pose.position.y = p.y();
      h.pose.pose.position.z = p.z();
    }
    h.pose.pose.orientation.w = 1.0;
    d.results.push_back(std::move(h));
    msg->detections.push_back(std::move(d));
  }
  s.truth_pub->publish(std::move(msg));
}

void SimWorld::publish_frame()
{
  State & s = *state_;
  if (!s.sweep) {return;}
  const LaserSweep & sw = *s.sweep;
  const int n = sw.frame_count();
  auto msg = std::make_unique<StripeFrame>();
  const int index = s.next_frame;
  const int64_t frame_ns = s.sweep_start_ns +
    static_cast<int64_t>(std::llround(std::max(0, index) * kFramePeriod * 1e9));
  const auto stamp = mantis::Time(frame_ns).to_msg();
  msg->header.stamp = stamp;
  msg->header.frame_id = "camera_optical_frame";
  msg->sweep_id = s.sweep_id;
  msg->frame_count = static_cast<uint32_t>(n);
  const double tick_rad = 2.0 * M_PI / LaserScannerParams{}.encoder_ticks;
  if (index < 0) {
    msg->image = to_image(sw.ambient_image(), stamp);
    msg->frame_index = 0;
    msg->stage_angle = sw.encoder_angle(0);
    msg->laser_on = false;
  } else {
    const LaserFrame f = sw.frame(index);
    msg->image = to_image(f.image, stamp);
    msg->frame_index = static_cast<uint32_t>(index);
    msg->stage_angle = f.encoder_angle;
    msg->laser_on = true;
  }
  msg->encoder_ticks = static_cast<int64_t>(std::llround(msg->stage_angle / tick_rad));
  {
    std::lock_guard<std::mutex> lock(s.addresses_mutex);
    s.addresses.push_back(msg.get());
  }
  s.frame_pub->publish(std::move(msg));
  ++s.next_frame;
  if (s.next_frame >= n) {
    auto info = std::make_unique<SweepInfo>();
    info->header.stamp = mantis::Time(s.sweep_start_ns).to_msg();
    info->header.frame_id = "camera_optical_frame";
    info->sweep_id = s.sweep_id;
    info->frame_count = static_cast<uint32_t>(n);
    info->start_angle = sw.encoder_angle(0);
    info->end_angle = sw.encoder_angle(n - 1);
    info->camera_info = to_camera_info(s.intrinsics, info->header.stamp);
    s.sweep_info_pub->publish(std::move(info));
    s.sweep.reset();
  }
}

}  // namespace mantis_sim

MANTIS_REGISTER_COMPONENT(mantis_sim::SimWorld)
