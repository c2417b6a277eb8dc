// The arm: URDF parsing, forward kinematics, trajectory following within limits, contacts.
#include <gtest/gtest.h>

#include <cmath>

#include "mantis_sim/arm.hpp"
#include "mantis_sim/arm_contacts.hpp"
#include "mantis_sim/objects.hpp"
#include "mantis_sim/camera.hpp"
#include "test_worlds.hpp"

using mantis_sim::ArmController;
using mantis_sim::ArmModel;
using mantis_sim::ArmTrajectory;

namespace
{
const std::string kUrdf = std::string(MANTIS_SIM_ROBOT_DIR) + "/mantis.urdf";

ArmModel mantis_arm()
{
  return ArmModel::from_urdf_file(kUrdf);
}

std::vector<double> zeros()
{
  return std::vector<double>(6, 0.0);
}

ArmTrajectory to(const std::vector<double>& q, double t)
{
  ArmTrajectory tr;
  tr.joint_names = mantis_arm().joint_names();
  tr.points.push_back({q, t});
  return tr;
}

const char* kMinimalUrdf = R"(<robot name="r">
  <link name="base_link"/>
  <joint name="j" type="%TYPE%"><parent link="base_link"/><child link="ee_link"/>
    <axis xyz="0 0 1"/><limit lower="%LO%" upper="1" velocity="1" effort="1"/></joint>
  <link name="ee_link"/></robot>)";

std::string minimal(const std::string& type, const std::string& lo)
{
  std::string s = kMinimalUrdf;
  s.replace(s.find("%TYPE%"), 6, type);
  s.replace(s.find("%LO%"), 4, lo);
  return s;
}
}  // namespace

TEST(Arm, UrdfParsesWithTheExpectedJoints)
{
  const ArmModel m = mantis_arm();
  EXPECT_EQ(m.robot_name(), "mantis");
  EXPECT_EQ(m.root_link(), "base_link");
  EXPECT_EQ(m.tip_link(), "ee_link");
  const std::vector<std::string> expected = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                             "wrist_roll_joint",   "wrist_pitch_joint",   "tool_roll_joint"};
  EXPECT_EQ(m.joint_names(), expected);
  const auto& lift = m.joints()[1];
  EXPECT_EQ(lift.lower, -2.0);
  EXPECT_EQ(lift.upper, 2.0);
  EXPECT_EQ(lift.max_velocity, 1.2);
  EXPECT_TRUE(lift.axis.isApprox(Eigen::Vector3d::UnitY()));
  EXPECT_EQ(m.collisions().size(), 7u);  // arm base, shoulder, upper arm, forearm, two wrist links, tool
}

TEST(Arm, ForwardKinematicsOfKnownPoses)
{
  const ArmModel m = mantis_arm();
  // Straight up: mount (0.10, -0.18, 0.45) + 0.08 + 0.10 + 0.35 + 0.30 + 0.06 + 0.06 + 0.10.
  EXPECT_LT((m.tip_pose(zeros()).translation() - Eigen::Vector3d(0.10, -0.18, 1.50)).norm(), 1e-12);
  // Shoulder lifted by +90 deg about +y: the 0.87 m above the shoulder (z = 0.63) now points along +x.
  std::vector<double> q = zeros();
  q[1] = M_PI / 2;
  const Eigen::Isometry3d T = m.tip_pose(q);
  EXPECT_LT((T.translation() - Eigen::Vector3d(0.97, -0.18, 0.63)).norm(), 1e-12);
  EXPECT_LT((T.linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  // Pan by 90 deg as well: the arm now points along +y from the pan axis.
  q[0] = M_PI / 2;
  EXPECT_LT((m.tip_pose(q).translation() - Eigen::Vector3d(0.10, -0.18 + 0.87, 0.63)).norm(), 1e-12);
  EXPECT_THROW(m.tip_pose({0.0}), std::invalid_argument);
}

TEST(Arm, BadUrdfGivesClearErrors)
{
  EXPECT_NO_THROW(ArmModel::from_urdf_string(minimal("revolute", "-1"), "ok.urdf"));
  try {
    ArmModel::from_urdf_string(minimal("revolute", "2"), "bad.urdf");
    FAIL() << "lower > upper accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bad.urdf"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("joint 'j'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ArmModel::from_urdf_string(minimal("prismatic", "-1"), "p.urdf"), std::invalid_argument);
  EXPECT_THROW(ArmModel::from_urdf_string("<robot", "broken.urdf"), std::invalid_argument);
  EXPECT_THROW(ArmModel::from_urdf_string(minimal("revolute", "-1"), "t.urdf", "no_such_link"),
               std::invalid_argument);
  EXPECT_THROW(ArmModel::from_urdf_file("/nonexistent/robot.urdf"), std::runtime_error);
}

TEST(Arm, FollowerRespectsVelocityAndAccelerationLimits)
{
  const ArmModel m = mantis_arm();
  mantis_sim::ArmControllerParams p;
  p.max_acceleration = 2.0;
  ArmController arm(m, p, zeros());
  const std::vector<double> goal = {1.5, -1.0, 1.2, 0.5, -0.7, 2.0};
  arm.set_trajectory(to(goal, 0.2));  // far faster than the limits allow
  const double dt = 0.01;
  bool limited = false;
  bool finished = false;
  std::vector<double> v_prev = arm.velocities();
  for (int k = 0; k < 1000 && !finished; ++k) {
    const auto r = arm.step(dt);
    finished = r.finished;
    for (size_t i = 0; i < 6; ++i) {
      limited = limited || r.velocity_limited[i];
      EXPECT_LE(std::abs(arm.velocities()[i]), m.joints()[i].max_velocity + 1e-12) << "joint " << i;
      EXPECT_LE(std::abs(arm.velocities()[i] - v_prev[i]), p.max_acceleration * dt + 1e-9) << "joint " << i;
      EXPECT_FALSE(r.position_clamped[i]);
    }
    v_prev = arm.velocities();
  }
  EXPECT_TRUE(limited);
  ASSERT_TRUE(finished);
  for (size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(arm.positions()[i], goal[i], 1e-3);
  }
  EXPECT_FALSE(arm.active());
}

TEST(Arm, SlowTrajectoryIsTrackedClosely)
{
  const ArmModel m = mantis_arm();
  ArmController arm(m, {}, zeros());
  ArmTrajectory tr;
  tr.joint_names = {"elbow_joint"};  // the other joints hold
  tr.points = {{{0.5}, 2.0}, {{0.0}, 4.0}};  // out and back
  arm.set_trajectory(tr);
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {  // 0.5 .. 1.5 s: well inside the first segment
    const auto r = arm.step(0.02);
    if (k >= 25) {
      worst = std::max(worst, r.max_tracking_error);
    }
  }
  EXPECT_NEAR(arm.positions()[2], 0.5 * 2.0 / 2.0, 0.01);  // at t = 2.0 s: 0.5 rad
  EXPECT_LT(worst, 0.01);
  EXPECT_EQ(arm.positions()[0], 0.0);
}

TEST(Arm, TargetsBeyondJointLimitsAreClampedAndReported)
{
  const ArmModel m = mantis_arm();
  ArmController arm(m, {}, zeros());
  ArmTrajectory tr;
  tr.joint_names = {"shoulder_lift_joint"};
  tr.points = {{{3.5}, 1.0}};
  arm.set_trajectory(tr);
  EXPECT_EQ(arm.clamped_points(), 1);
  for (int k = 0; k < 400; ++k) {
    arm.step(0.02);
    EXPECT_LE(arm.positions()[1], 2.0);
  }
  EXPECT_NEAR(arm.positions()[1], 2.0, 1e-3);
}

TEST(Arm, BadTrajectoriesAreRejected)
{
  ArmController arm(mantis_arm(), {}, zeros());
  ArmTrajectory tr;
  tr.joint_names = {"elbow"};
  tr.points = {{{0.1}, 1.0}};
  EXPECT_THROW(arm.set_trajectory(tr), std::invalid_argument);
  tr.joint_names = {"elbow_joint", "elbow_joint"};
  tr.points = {{{0.1, 0.1}, 1.0}};
  EXPECT_THROW(arm.set_trajectory(tr), std::invalid_argument);
  tr.joint_names = {"elbow_joint"};
  tr.points = {{{0.1}, 1.0}, {{0.2}, 0.5}};
  EXPECT_THROW(arm.set_trajectory(tr), std::invalid_argument);
  tr.points = {{{0.1, 0.2}, 1.0}};
  EXPECT_THROW(arm.set_trajectory(tr), std::invalid_argument);
  EXPECT_THROW(ArmController(mantis_arm(), {}, {0, 3.0, 0, 0, 0, 0}), std::invalid_argument);
}

TEST(Arm, MovingIntoADeskReportsAContact)
{
  mantis_sim::World w = mantis_sim::test::room_with_desk();
  const ArmModel m = mantis_arm();
  mantis_sim::ArmCollisionChecker checker(w, m);
  EXPECT_GT(checker.static_obstacle_count(), 4u);
  // Base at (1.0, 2.18) facing +x: the arm's pan axis stands at (1.10, 2.0), 0.2 m before the desk.
  const Eigen::Isometry3d T_map_base = mantis_sim::base_pose_to_isometry(1.0, 2.18, 0.0);
  EXPECT_TRUE(checker.check(T_map_base, zeros()).empty());
  ArmController arm(m, {}, zeros());
  // Reach forward and down: the forearm comes down through the desk top.
  arm.set_trajectory(to({0.0, 1.2, 0.9, 0.0, 0.0, 0.0}, 2.0));
  std::vector<mantis_sim::ArmContact> first;
  int contact_step = -1;
  for (int k = 0; k < 300 && contact_step < 0; ++k) {
    arm.step(0.02);
    first = checker.check(T_map_base, arm.positions());
    if (!first.empty()) {
      contact_step = k;
    }
  }
  ASSERT_GE(contact_step, 0) << "no contact reported";
  EXPECT_GT(contact_step, 10);  // not at the start: the arm had to move into the desk
  bool desk_hit = false;
  for (const auto& c : first) {
    if (c.obstacle_id == "desk") {
      desk_hit = true;
      EXPECT_EQ(c.obstacle_kind, "furniture");
      EXPECT_NEAR(c.position.z(), 0.735, 0.05);
      EXPECT_GT(c.position.x(), 1.29);
    }
  }
  EXPECT_TRUE(desk_hit);
}

TEST(Arm, AMugOnTheDeskIsHitBeforeTheDeskTop)
{
  mantis_sim::World w = mantis_sim::test::room_with_desk();
  const ArmModel m = mantis_arm();
  const Eigen::Isometry3d T_map_base = mantis_sim::base_pose_to_isometry(1.0, 2.18, 0.0);
  // The step at which the forearm reaches the bare desk top.
  auto first_contact = [&](const mantis_sim::World& world, std::vector<mantis_sim::ArmContact>& contacts) {
      mantis_sim::ArmCollisionChecker checker(world, m);
      ArmController arm(m, {}, zeros());
      arm.set_trajectory(to({0.0, 1.2, 0.9, 0.0, 0.0, 0.0}, 2.0));
      for (int k = 0; k < 300; ++k) {
        arm.step(0.02);
        contacts = checker.check(T_map_base, arm.positions());
        if (!contacts.empty()) {return k;}
      }
      return -1;
    };
  std::vector<mantis_sim::ArmContact> contacts;
  const int bare = first_contact(w, contacts);
  ASSERT_GT(bare, 0);
  ASSERT_EQ(contacts.front().obstacle_id, "desk");
  // A mug standing on the desk top where the forearm comes down.
  const Eigen::Vector3d at = contacts.front().position;
  mantis_sim::SceneObject mug;
  mug.id = "mug_under_the_arm";
  mug.object_class = "mug";
  mug.params = mantis_sim::sample_object_params("mug", 7);
  mug.pose.position = {at.x() + 0.02, at.y(), 0.75};
  mug.support = "desk";
  w.objects.push_back(mug);
  const int with_mug = first_contact(w, contacts);
  ASSERT_GE(with_mug, 0);
  EXPECT_LT(with_mug, bare);  // the mug stands above the top: it is reached first
  ASSERT_FALSE(contacts.empty());
  EXPECT_EQ(contacts.front().obstacle_id, "mug_under_the_arm");
  EXPECT_EQ(contacts.front().obstacle_kind, "object");
  EXPECT_GT(contacts.front().position.z(), 0.75);
}

TEST(Arm, ArmAgainstAClosedDoorReportsTheDoor)
{
  mantis_sim::World w = mantis_sim::test::room_with_door(true);
  const ArmModel m = mantis_arm();
  mantis_sim::ArmCollisionChecker checker(w, m);
  // Base outside the door (x = -0.6) facing it: the arm lifted forward reaches x ~ 0.37 through the leaf at x = 0.
  const Eigen::Isometry3d T_map_base = mantis_sim::base_pose_to_isometry(-0.6, 2.18, 0.0);
  EXPECT_TRUE(checker.check(T_map_base, zeros()).empty());
  std::vector<double> q = zeros();
  q[1] = M_PI / 2;
  const auto contacts = checker.check(T_map_base, q);
  ASSERT_FALSE(contacts.empty());
  EXPECT_TRUE(std::any_of(contacts.begin(), contacts.end(),
                          [](const auto& c) { return c.obstacle_id == "door" && c.obstacle_kind == "door"; }));
  // Wide open, the leaf is out of the way.
  w.doors[0].open_angle = M_PI / 2;
  const auto open = checker.check(T_map_base, q);
  EXPECT_TRUE(std::none_of(open.begin(), open.end(), [](const auto& c) { return c.obstacle_kind == "door"; }));
}

TEST(Arm, SameTrajectorySameMotion)
{
  auto run = []() {
    ArmController arm(mantis_arm(), {}, zeros());
    arm.set_trajectory(to({0.3, -0.4, 0.8, 0.1, 0.2, -0.3}, 0.7));
    std::vector<double> out;
    for (int k = 0; k < 120; ++k) {
      arm.step(0.02);
      out.insert(out.end(), arm.positions().begin(), arm.positions().end());
    }
    return out;
  };
  EXPECT_EQ(run(), run());
}
