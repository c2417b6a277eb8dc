// Kinematic differential-drive base with wheel odometry. Input is a
// /cmd_vel-like twist (linear x, angular z); the base moves unless its circular
// footprint would touch a wall, furniture or a door leaf: then it stops where it
// was and reports the contact. Driving forward into an unlatched, unlocked door
// (moving in the direction the leaf opens) swings it open just enough to let the base pass;
// a latched or locked door does not move (contact is reported instead).
// Odometry integrates the wheel rotations with seeded slip noise.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "mantis_sim/door_dynamics.hpp"
#include "mantis_sim/map_export.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim
{

struct Twist2D
{
  double linear = 0.0;   ///< m/s along base x
  double angular = 0.0;  ///< rad/s about z
};

struct BaseParams
{
  double radius = 0.3;            ///< footprint radius [m]
  double wheel_separation = 0.45; ///< [m]
  double wheel_radius = 0.08;     ///< [m]
  double max_linear = 0.6;        ///< [m/s]
  double max_angular = 1.5;       ///< [rad/s]
  double slip_sigma = 0.01;       ///< relative noise on each wheel increment (odometry only)
  double max_step = 0.01;         ///< collision sub-step [m]
  uint32_t seed = 0;
  void validate() const;          ///< throws std::invalid_argument naming the field
};

struct BaseStepResult
{
  bool contact = false;        ///< motion was blocked this step
  std::string contact_id;      ///< id of the wall/furniture/door that blocked it
  std::string contact_kind;    ///< "wall", "furniture" or "door"
  int pushed_door = -1;        ///< index of a door pushed open this step (-1 none)
  double door_angle = 0.0;     ///< its new angle [rad]
};

struct Odometry
{
  Pose2D pose;                  ///< odom-frame pose integrated from the wheels (starts at 0)
  Twist2D twist;                ///< measured velocity
  double left_wheel = 0.0;      ///< cumulated wheel angles [rad]
  double right_wheel = 0.0;
};

class DiffDriveBase
{
public:
  /// `world` is borrowed and must outlive the base; pushed doors change its open_angle
  /// (call Renderer::set_door_angle with the step result to keep a renderer in sync).
  DiffDriveBase(World& world, const BaseParams& params, const Pose2D& start);

  /// Apply `cmd` (clamped to the limits) for `dt` seconds.
  BaseStepResult step(const Twist2D& cmd, double dt);

  const Pose2D& pose() const { return pose_; }  ///< true pose (map frame); evaluation only
  const Odometry& odometry() const { return odom_; }
  const BaseParams& params() const { return params_; }
  /// True when the footprint at `p` touches no obstacle.
  bool is_free(const Pose2D& p) const;

  /// Route door pushes through `doors` (borrowed, built on the same World; nullptr = the
  /// kinematic default): the base then opens a door that doors->free_to_swing() allows and
  /// gives the leaf the angular velocity of the push (DoorDynamics::push_to), so it swings on
  /// under its damping after the base stops.
  void set_door_dynamics(DoorDynamics* doors) { doors_ = doors; }
  /// True when the leaf of door `door_index` at `angle` would touch the base footprint
  /// (a DoorDynamics leaf blocker, so a swinging leaf stops at the base).
  bool leaf_blocked(size_t door_index, double angle) const;

private:
  /// Index into obstacles_ of the first obstacle the footprint at p touches, -1 none; doors included.
  int collision(const Pose2D& p, int* door_index) const;
  World& world_;
  BaseParams params_;
  Pose2D pose_;
  Odometry odom_;
  std::vector<Box2D> statics_;
  std::mt19937 rng_;
  DoorDynamics* doors_ = nullptr;
};

}  // namespace mantis_sim
