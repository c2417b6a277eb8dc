// Copyright 2026 Mantis developers. Apache-2.0.
// SimWorld as a component in one process: odometry under /cmd_vel, ~/teleport, and a ~/sweep whose
// stripe frames and SweepInfo are stamped on the simulated clock.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "diagnostic_msgs/msg/diagnostic_array.hpp"
#include "geometry_msgs/msg/twist.hpp"
#include "sensor_msgs/msg/joint_state.hpp"
#include "trajectory_msgs/msg/joint_trajectory.hpp"
#include "mantis_msgs/msg/stripe_frame.hpp"
#include "mantis_msgs/msg/sweep_info.hpp"
#include "mantis_msgs/srv/scan.hpp"
#include "mantis_runtime/mantis.hpp"
#include "mantis_sim/components/sim_world.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "nav_msgs/msg/odometry.hpp"
#include "rosgraph_msgs/msg/clock.hpp"
#include "std_srvs/srv/trigger.hpp"
#include "mantis_runtime/tf.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"

namespace
{
using namespace std::chrono_literals;

const std::string kWorld = MANTIS_SIM_WORLDS_DIR "/office4.yaml";

std::shared_ptr<mantis::Context> make_context()
{
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  const unsigned domain = 1 + static_cast<unsigned>(::getpid()) % 200;
  ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  mantis::InitOptions o;
  o.domain_id = domain;
  o.localhost_only = true;
  return mantis::Context::make({}, o);
}

mantis::NodeOptions sim_options(const std::shared_ptr<mantis::Context> & ctx, double rtf)
{
  return mantis::NodeOptions().context(ctx).parameter_overrides(
    {{"world", kWorld}, {"real_time_factor", rtf}, {"lidar_rate_hz", 5.0}});
}

template<class Pred>
bool spin_until(mantis::Executor & ex, Pred done, std::chrono::seconds limit)
{
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) {return false;}
    ex.spin_once(20ms);
  }
  return true;
}

TEST(SimWorld, OdometryFollowsCmdVelAndTeleportPlacesTheRobot)
{
  auto ctx = make_context();
  auto sim = std::make_shared<mantis_sim::SimWorld>(sim_options(ctx, 4.0));
  auto probe = std::make_shared<mantis::Node>("probe", mantis::NodeOptions().context(ctx));
  std::shared_ptr<const nav_msgs::msg::Odometry> odom;
  auto odom_sub = probe->create_subscription<nav_msgs::msg::Odometry>("/odom", mantis::QoS(10).reliable(),
      [&](std::shared_ptr<const nav_msgs::msg::Odometry> m) {odom = m;});
  auto cmd_pub = probe->create_publisher<geometry_msgs::msg::Twist>("/cmd_vel", mantis::QoS(10).reliable());
  mantis::SingleThreadedExecutor ex(ctx);
  ex.add_node(sim);
  ex.add_node(probe);
  ASSERT_TRUE(spin_until(ex, [&] {return odom != nullptr;}, 10s));
  EXPECT_NEAR(odom->pose.pose.orientation.z, 0.0, 1e-9);
  const std::vector<double> start = sim->true_pose();
  geometry_msgs::msg::Twist turn;
  turn.angular.z = 1.0;  // turning in place cannot collide
  cmd_pub->publish(turn);
  // yaw = 2 atan2(qz, qw) of odom -> base_link
  const auto yaw = [&] {return 2.0 * std::atan2(odom->pose.pose.orientation.z, odom->pose.pose.orientation.w);};
  ASSERT_TRUE(spin_until(ex, [&] {return std::abs(yaw()) > 0.3;}, 20s)) << "odom yaw " << yaw();
  const std::vector<double> moved = sim->true_pose();
  EXPECT_GT(std::abs(std::remainder(moved[2] - start[2], 2 * M_PI)), 0.25);
  cmd_pub->publish(geometry_msgs::msg::Twist{});

  // Teleport to desk 1's first scan pose.
  const mantis_sim::World world = mantis_sim::load_world(kWorld);
  ASSERT_GE(world.annotations.desks.size(), 2u);
  ASSERT_TRUE(sim->set_parameter(mantis::Parameter("teleport_desk", int64_t{1})).successful);
  auto client = probe->create_client<std_srvs::srv::Trigger>("/sim_world/teleport");
  ASSERT_TRUE(spin_until(ex, [&] {return client->service_is_ready();}, 10s));
  auto fut = client->async_send_request(std_srvs::srv::Trigger::Request{});
  ASSERT_TRUE(spin_until(ex, [&] {return fut.wait_for(0s) == std::future_status::ready;}, 10s));
  ASSERT_TRUE(fut.get()->success) << fut.get()->message;
  const auto & target = world.annotations.desks[1].scan_poses.front();
  const std::vector<double> now = sim->true_pose();
  EXPECT_NEAR(now[0], target.x, 1e-6);
  EXPECT_NEAR(now[1], target.y, 1e-6);
  ex.remove_node(probe);
  ex.remove_node(sim);
}

TEST(SimWorld, SweepFramesAndInfoAreStampedOnTheSimClock)
{
  auto ctx = make_context();
  auto sim = std::make_shared<mantis_sim::SimWorld>(sim_options(ctx, 20.0));
  auto probe = std::make_shared<mantis::Node>("probe", mantis::NodeOptions().context(ctx));
  std::vector<std::shared_ptr<const mantis_msgs::msg::StripeFrame>> frames;
  std::shared_ptr<const mantis_msgs::msg::SweepInfo> info;
  std::shared_ptr<const rosgraph_msgs::msg::Clock> clock;
  auto frame_sub = probe->create_subscription<mantis_msgs::msg::StripeFrame>("/scanner/stripe_frames",
      mantis::QoS(64).reliable(), [&](std::shared_ptr<const mantis_msgs::msg::StripeFrame> f) {
        frames.push_back(f);
      });
  auto info_sub = probe->create_subscription<mantis_msgs::msg::SweepInfo>("/scanner/sweep_info",
      mantis::QoS(10).reliable(), [&](std::shared_ptr<const mantis_msgs::msg::SweepInfo> m) {info = m;});
  auto clock_sub = probe->create_subscription<rosgraph_msgs::msg::Clock>("/clock", mantis::ClockQoS(),
      [&](std::shared_ptr<const rosgraph_msgs::msg::Clock> m) {clock = m;});
  std::shared_ptr<const vision_msgs::msg::Detection2DArray> truth;
  auto truth_sub = probe->create_subscription<vision_msgs::msg::Detection2DArray>("/sim/ground_truth",
      mantis::QoS(10).reliable(), [&](std::shared_ptr<const vision_msgs::msg::Detection2DArray> m) {truth = m;});
  mantis::TfBuffer tf_buffer;
  mantis::TransformListener tf_listener(tf_buffer, *probe);
  auto client = probe->create_client<mantis_msgs::srv::Scan>("/sim_world/sweep");
  mantis::SingleThreadedExecutor ex(ctx);
  ex.add_node(sim);
  ex.add_node(probe);
  ASSERT_TRUE(spin_until(ex, [&] {return client->service_is_ready() && clock != nullptr;}, 10s));
  mantis_msgs::srv::Scan_Request req;
  req.frame_count = 40;
  auto fut = client->async_send_request(req);
  ASSERT_TRUE(spin_until(ex, [&] {return fut.wait_for(0s) == std::future_status::ready;}, 20s));
  ASSERT_TRUE(fut.get()->success) << fut.get()->message;
  ASSERT_TRUE(spin_until(ex, [&] {return info != nullptr;}, 60s));
  ASSERT_EQ(frames.size(), 41u);  // ambient + 40 laser frames
  EXPECT_FALSE(frames.front()->laser_on);
  const int64_t start_ns = mantis::Time(frames.front()->header.stamp).nanoseconds();
  EXPECT_GT(start_ns, 0);
  for (size_t i = 1; i < frames.size(); ++i) {
    const auto & f = *frames[i];
    EXPECT_TRUE(f.laser_on);
    EXPECT_EQ(f.frame_index, i - 1);
    EXPECT_EQ(f.frame_count, 40u);
    EXPECT_EQ(f.sweep_id, fut.get()->sweep_id);
    EXPECT_EQ(mantis::Time(f.header.stamp).nanoseconds() - start_ns, static_cast<int64_t>(i - 1) * 10000000);
    EXPECT_EQ(f.image.width, 640u);
    EXPECT_EQ(f.image.encoding, "rgb8");
    if (i >= 2) {EXPECT_GT(f.stage_angle, frames[i - 1]->stage_angle);}  // the stage sweeps one way
  }
  EXPECT_EQ(info->frame_count, 40u);
  EXPECT_EQ(mantis::Time(info->header.stamp).nanoseconds(), start_ns);
  EXPECT_NEAR(info->start_angle, frames[1]->stage_angle, 1e-12);
  EXPECT_NEAR(info->end_angle, frames.back()->stage_angle, 1e-12);
  EXPECT_EQ(info->camera_info.k[0], 525.0);

  // Ground truth of the sweep: stamped like its first frame, boxes inside the image, sim classes.
  ASSERT_NE(truth, nullptr);
  EXPECT_EQ(mantis::Time(truth->header.stamp).nanoseconds(), start_ns);
  EXPECT_EQ(truth->header.frame_id, "camera_optical_frame");
  ASSERT_FALSE(truth->detections.empty()) << "desk 0's scan pose sees objects in office4";
  for (const auto & d : truth->detections) {
    ASSERT_EQ(d.results.size(), 1u);
    EXPECT_FALSE(d.id.empty());
    EXPECT_NE(d.results[0].hypothesis.class_id, "unknown");
    EXPECT_GT(d.results[0].hypothesis.score, 0.0);
    EXPECT_LE(d.results[0].hypothesis.score, 1.0 + 1e-9);
    EXPECT_GE(d.bbox.center.position.x - 0.5 * d.bbox.size_x, 0.0);
    EXPECT_LE(d.bbox.center.position.x + 0.5 * d.bbox.size_x, 640.0);
    EXPECT_GT(d.results[0].pose.pose.position.z, 0.3) << "objects stand on desks";
  }
  // map -> base_link through TF is the true pose (the simulator is the localiser).
  const std::vector<double> pose = sim->true_pose();
  ASSERT_TRUE(spin_until(ex, [&] {return tf_buffer.can_transform("map", "base_link");}, 10s));
  const Eigen::Isometry3d T_map_base = tf_buffer.lookup("map", "base_link");
  EXPECT_NEAR(T_map_base.translation().x(), pose[0], 1e-6);
  EXPECT_NEAR(T_map_base.translation().y(), pose[1], 1e-6);
  ex.remove_node(probe);
  ex.remove_node(sim);
}

TEST(SimWorld, ArmFollowsJointTrajectoryAndDoorStatesArePublished)
{
  auto ctx = make_context();
  auto sim = std::make_shared<mantis_sim::SimWorld>(sim_options(ctx, 4.0));
  auto probe = std::make_shared<mantis::Node>("probe", mantis::NodeOptions().context(ctx));
  std::shared_ptr<const sensor_msgs::msg::JointState> js;
  std::shared_ptr<const diagnostic_msgs::msg::DiagnosticArray> doors;
  auto js_sub = probe->create_subscription<sensor_msgs::msg::JointState>("/joint_states",
      mantis::QoS(10).reliable(), [&](std::shared_ptr<const sensor_msgs::msg::JointState> m) {js = m;});
  auto doors_sub = probe->create_subscription<diagnostic_msgs::msg::DiagnosticArray>("/sim/door_states",
      mantis::QoS(10).reliable(), [&](std::shared_ptr<const diagnostic_msgs::msg::DiagnosticArray> m) {doors = m;});
  auto traj_pub = probe->create_publisher<trajectory_msgs::msg::JointTrajectory>("/arm/joint_trajectory",
      mantis::QoS(10).reliable());
  mantis::SingleThreadedExecutor ex(ctx);
  ex.add_node(sim);
  ex.add_node(probe);
  ASSERT_TRUE(spin_until(ex, [&] {return js != nullptr && doors != nullptr;}, 10s));
  ASSERT_EQ(js->name.size(), 8u);
  EXPECT_EQ(js->name[2], "shoulder_pan_joint");
  EXPECT_EQ(js->velocity.size(), js->name.size());
  ASSERT_EQ(doors->status.size(), 4u);  // office4 has four doors, all closed
  EXPECT_EQ(doors->status[0].name, "door00");
  EXPECT_EQ(doors->status[0].values[0].key, "open_angle");
  EXPECT_EQ(std::stod(doors->status[0].values[0].value), 0.0);
  trajectory_msgs::msg::JointTrajectory tr;
  tr.joint_names = {"shoulder_pan_joint"};
  tr.points.resize(1);
  tr.points[0].positions = {0.6};
  tr.points[0].time_from_start.sec = 1;
  traj_pub->publish(tr);
  double max_speed = 0.0;
  ASSERT_TRUE(spin_until(ex, [&] {
      max_speed = std::max(max_speed, std::abs(js->velocity[2]));
      return std::abs(js->position[2] - 0.6) < 2e-3;
    }, 20s));
  EXPECT_LE(max_speed, 1.5 + 1e-9);  // shoulder pan velocity limit in mantis.urdf
}

TEST(SimWorld, MissingWorldFileIsRejectedNamingIt)
{
  auto ctx = make_context();
  const std::string missing = "/nonexistent/world.yaml";
  try {
    mantis_sim::SimWorld sim(mantis::NodeOptions().context(ctx).parameter_overrides({{"world", missing}}));
    FAIL() << "constructed with a missing world";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

}  // namespace
