// One fixed-step update of everything that moves in the simulator: the
// differential-drive base (DiffDriveBase), the doors (DoorDynamics; the base
// pushes unlatched doors through it and a swinging leaf stops at the base) and
// the arm (ArmController following joint trajectories), followed by the contact
// check (base contacts from the base step, arm-world contacts from
// ArmCollisionChecker). The end effector (the tip link origin, a sphere of
// kEffectorRadius) presses door levers and pushes leaves kinematically
// (DoorDynamics::effector_contact). What SimWorld runs each tick, without the runtime.
//
//   mantis_sim::SimDynamics dyn(world, BaseParams{}, start, ArmModel::from_urdf_file(urdf));
//   dyn.arm().set_trajectory(tr);
//   SimStepReport r = dyn.step({0.2, 0.0}, 0.02);   // r.contacts, r.changed_doors ...
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mantis_sim/arm.hpp"
#include "mantis_sim/arm_contacts.hpp"
#include "mantis_sim/base.hpp"
#include "mantis_sim/door_dynamics.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim
{

/// Radius of the end effector's contact sphere at the tip link origin [m].
constexpr double kEffectorRadius = 0.015;

struct SimContact
{
  std::string body;           ///< "base" or the arm link
  std::string obstacle_id;    ///< wall, furniture or door id
  std::string obstacle_kind;  ///< "wall", "furniture", "door" or "door_handle" (the effector on a lever)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< map frame (base: the base centre at floor level)
  double penetration_depth = 0.0;                      ///< [m] (0 for the base: it stops before touching)
};

struct SimStepReport
{
  BaseStepResult base;
  ArmStepReport arm;
  EffectorDoorContact effector;      ///< the end effector on a lever or leaf
  std::vector<SimContact> contacts;  ///< base first, then arm contacts
  std::vector<size_t> changed_doors; ///< doors whose leaf or lever moved (update a renderer with these)
};

class SimDynamics
{
public:
  /// `world` is borrowed (its doors are the door state) and must outlive this object.
  /// The arm starts at zero joint angles (clamped into the joint limits).
  SimDynamics(World& world, const BaseParams& base_params, const Pose2D& start, const ArmModel& arm_model,
              const ArmControllerParams& arm_params = {}, const DoorDynamicsParams& door_params = {});
  ~SimDynamics();
  SimDynamics(const SimDynamics&) = delete;
  SimDynamics& operator=(const SimDynamics&) = delete;

  /// Base, doors and arm by `dt` seconds, then contacts at the new state.
  SimStepReport step(const Twist2D& cmd, double dt);
  /// Put the base at `pose` (odometry restarts); throws std::invalid_argument when not free.
  void reset_base(const Pose2D& pose);

  DiffDriveBase& base() { return *base_; }
  const DiffDriveBase& base() const { return *base_; }
  DoorDynamics& doors() { return doors_; }
  ArmController& arm() { return arm_; }
  const ArmController& arm() const { return arm_; }
  const ArmModel& arm_model() const { return arm_.model(); }

private:
  void attach_base();
  World& world_;
  BaseParams base_params_;
  std::unique_ptr<DiffDriveBase> base_;
  DoorDynamics doors_;
  ArmController arm_;
  ArmCollisionChecker checker_;
};

}  // namespace mantis_sim
