// The robot arm: a serial chain read from URDF (config/robot/mantis.urdf, parsed with
// urdfdom), forward kinematics, and a joint trajectory follower that respects the
// joints' position and velocity limits (from URDF) and acceleration limits
// (ArmControllerParams), clamping what asks for more and reporting it.
//
//   auto model = mantis_sim::ArmModel::from_urdf_file("config/robot/mantis.urdf");
//   mantis_sim::ArmController arm(model, {}, std::vector<double>(model.joints().size(), 0.0));
//   arm.set_trajectory(trajectory);            // joint names + (positions, time_from_start) points
//   auto report = arm.step(0.02);              // fixed simulated time step
//   Eigen::Isometry3d T_base_ee = model.tip_pose(arm.positions());
//
// Frames: every pose is in the chain's root link (base_link for mantis.urdf).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <map>
#include <string>
#include <vector>

namespace mantis_sim
{

/// An actuated (revolute) joint of the chain.
struct ArmJointInfo
{
  std::string name;
  std::string parent_link;
  std::string child_link;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< parent link -> joint frame at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          ///< unit, in the joint frame
  double lower = 0.0;         ///< [rad]
  double upper = 0.0;         ///< [rad]
  double max_velocity = 0.0;  ///< [rad/s]
  double max_effort = 0.0;    ///< [N m]
};

/// A collision shape of a link (URDF <collision>): "box" (size = full extents), "cylinder"
/// (size = radius, length, 0; axis along the shape's z) or "sphere" (size = radius, 0, 0).
struct LinkCollision
{
  std::string link;
  std::string shape;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< link -> shape frame
};

class ArmModel
{
public:
  /// Parse URDF text. The chain runs from the model's root link to `tip_link`; its movable
  /// joints must be revolute with limits (lower < upper, velocity > 0). Throws
  /// std::invalid_argument naming `source` and the offending link or joint.
  static ArmModel from_urdf_string(const std::string& xml, const std::string& source = "<string>",
                                   const std::string& tip_link = "ee_link");
  /// Read and parse a URDF file (throws std::runtime_error when it cannot be read).
  static ArmModel from_urdf_file(const std::string& path, const std::string& tip_link = "ee_link");

  const std::string& robot_name() const { return robot_name_; }
  const std::string& root_link() const { return root_link_; }
  const std::string& tip_link() const { return tip_link_; }
  /// The revolute joints from root to tip; a joint vector `q` is in this order.
  const std::vector<ArmJointInfo>& joints() const { return joints_; }
  std::vector<std::string> joint_names() const;
  /// Index of joint `name` in joints(), -1 when absent.
  int joint_index(const std::string& name) const;
  /// Collision shapes of the chain's links, the root link excluded (the mobile base is
  /// handled by DiffDriveBase).
  const std::vector<LinkCollision>& collisions() const { return collisions_; }

  /// Pose of every link of the chain in the root frame (root included). Throws
  /// std::invalid_argument when q has the wrong size or is not finite.
  std::map<std::string, Eigen::Isometry3d> link_poses(const std::vector<double>& q) const;
  /// Pose of the tip link in the root frame.
  Eigen::Isometry3d tip_pose(const std::vector<double>& q) const;

private:
  struct Segment
  {
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    int q_index = -1;  ///< -1: fixed joint
    std::string child_link;
  };
  std::string robot_name_;
  std::string root_link_;
  std::string tip_link_;
  std::vector<Segment> segments_;
  std::vector<ArmJointInfo> joints_;
  std::vector<LinkCollision> collisions_;
};

struct ArmTrajectoryPoint
{
  std::vector<double> positions;  ///< one per trajectory joint name [rad]
  double time_from_start = 0.0;   ///< [s], strictly increasing along the trajectory
};

/// A joint trajectory as in trajectory_msgs/JointTrajectory (positions only; the follower
/// interpolates positions linearly between points and derives velocities itself).
struct ArmTrajectory
{
  std::vector<std::string> joint_names;  ///< a subset of the model's joints; others hold
  std::vector<ArmTrajectoryPoint> points;
};

struct ArmControllerParams
{
  double max_acceleration = 3.0;  ///< [rad/s^2], every joint
  double goal_tolerance = 1e-3;   ///< [rad] finished when every joint is this close and slow
  void validate() const;          ///< throws std::invalid_argument naming the field
};

/// What the follower did in one step.
struct ArmStepReport
{
  bool active = false;    ///< a trajectory is being followed
  bool finished = false;  ///< the trajectory ended this step (goal reached)
  std::vector<bool> velocity_limited;      ///< per joint: the wanted speed exceeded the limit
  std::vector<bool> acceleration_limited;  ///< per joint: the speed change exceeded the limit
  std::vector<bool> position_clamped;      ///< per joint: stopped at a joint limit
  double max_tracking_error = 0.0;         ///< max |q_desired - q| after the step [rad]
};

class ArmController
{
public:
  /// `model` is copied. Throws std::invalid_argument for bad params or an initial
  /// position of the wrong size or outside the joint limits.
  ArmController(const ArmModel& model, const ArmControllerParams& params, const std::vector<double>& q0);

  /// Start following `trajectory` from the current state (replacing any previous one). Points
  /// outside the joint limits are clamped to them and counted in clamped_points(). Throws
  /// std::invalid_argument for unknown or repeated joint names, wrong point sizes, non-finite
  /// values or times that do not increase.
  void set_trajectory(const ArmTrajectory& trajectory);
  /// Stop following (decelerate to rest within the acceleration limit).
  void stop();

  /// Advance by `dt` seconds (one control step; dt in (0, 1]).
  ArmStepReport step(double dt);

  const std::vector<double>& positions() const { return q_; }
  const std::vector<double>& velocities() const { return v_; }
  bool active() const { return active_; }
  /// Trajectory points changed by set_trajectory to respect the joint limits.
  int clamped_points() const { return clamped_points_; }
  const ArmModel& model() const { return model_; }

private:
  std::vector<double> desired(double t) const;
  double stop_point(double t, size_t joint) const;
  ArmModel model_;
  ArmControllerParams params_;
  std::vector<double> q_;
  std::vector<double> v_;
  std::vector<double> start_;                    ///< positions when the trajectory started
  std::vector<double> times_;                    ///< point times
  std::vector<std::vector<double>> waypoints_;   ///< full joint vectors per point
  double t_ = 0.0;
  bool active_ = false;
  int clamped_points_ = 0;
};

}  // namespace mantis_sim
