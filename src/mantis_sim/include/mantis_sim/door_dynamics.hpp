// Door dynamics: each door leaf is a 1-DOF rigid body (a uniform plate of the
// door's `mass` rotating about its hinge, moment of inertia m w^2 / 3) with
// viscous hinge damping, integrated with a fixed time step. Inputs per step:
// forces on the leaf (pushes, e.g. by the end effector or the base), forces on
// the lever handle, or a commanded lever angle. The lever is a return spring
// (angle = press torque / Door::handle.stiffness, up to kMaxLeverAngle); at or
// beyond Door::latch_release_angle the latch of an unlocked door is withdrawn.
// A latched or locked door that is closed does not move: the frame takes the
// torque (reported as `held`). The leaf stops at closed (0, the door frame) and
// at pi/2 (the wall). The simulated doors have no closer spring, so a withdrawn
// latch does not re-engage.
//
//   mantis_sim::DoorDynamics doors(world);   // borrows world; state lives in world.doors
//   doors.apply_handle_force(0, lever_point, {0, 0, -20});   // press the lever down
//   doors.apply_leaf_force(0, push_point, push_force);        // push the leaf
//   doors.step(0.02);                                         // forces apply for this step only
//   double angle = world.doors[0].open_angle;
//
// The renderer is not touched: call Renderer::set_door_angle / set_door_lever
// with the changed doors (changed_doors()) to keep images in sync.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "mantis_sim/world.hpp"

namespace mantis_sim
{

struct DoorDynamicsParams
{
  double time_step = 0.001;  ///< fixed integration step [s]
  void validate() const;     ///< throws std::invalid_argument naming the field
};

/// State of one door after a step.
struct DoorState
{
  double angle = 0.0;        ///< leaf opening angle [rad], 0 = closed
  double velocity = 0.0;     ///< opening angular velocity [rad/s]
  double lever_angle = 0.0;  ///< lever pressed down [rad]
  bool latched = true;
  bool locked = false;
  /// The closed leaf was pushed in the opening direction but the latch or lock held it.
  bool held = false;
  /// Opening torque about the hinge applied in the last step [N m] (before the stops).
  double applied_torque = 0.0;
};

/// Geometry of a door's lever on one face, in the map frame (for contacts with an end effector).
struct LeverGeometry
{
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();      ///< lever axis point on the bar's centre line
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< unit, pivot -> lever tip (at the current lever angle)
  double length = 0.0;
  double radius = 0.0;
};

/// What an end effector did to the doors in one effector_contact() call.
struct EffectorDoorContact
{
  int door = -1;              ///< door touched (-1 none)
  bool on_lever = false;      ///< touching a lever (pressing it down)
  double lever_angle = 0.0;   ///< lever angle the contact asks for [rad]
  bool lever_at_stop = false; ///< the lever is at kMaxLeverAngle and the effector goes further
  bool on_leaf = false;       ///< touching the leaf from the side that pushes it open
  bool pushed = false;        ///< the leaf was pushed open (DoorDynamics::push_to)
};

class DoorDynamics
{
public:
  /// `world` is borrowed and must outlive this object; its doors' open_angle, lever_angle
  /// and latched are the state. Throws std::invalid_argument for bad params or doors.
  explicit DoorDynamics(World& world, const DoorDynamicsParams& params = {});

  /// Add a force [N] acting at `point` (map frame) on the leaf of door `i` for the next step.
  /// Only the torque about the vertical hinge axis matters. Throws std::out_of_range.
  void apply_leaf_force(size_t i, const Eigen::Vector3d& point, const Eigen::Vector3d& force);
  /// Add a force [N] on the lever of door `i` at `point` (map frame) for the next step: its torque
  /// about the lever's spindle, in the pressing-down sense, turns the lever against its spring.
  void apply_handle_force(size_t i, const Eigen::Vector3d& point, const Eigen::Vector3d& force);
  /// Hold the lever of door `i` at `lever_angle` (0..kMaxLeverAngle) until released with 0;
  /// a handle force can turn it further. Throws std::invalid_argument for an angle out of range.
  void command_lever(size_t i, double lever_angle);
  /// Kinematic push by a body much heavier than the leaf (the base): open door `i` to at least
  /// `min_angle` within `dt` seconds, giving the leaf the matching angular velocity. Returns false
  /// (and changes nothing) when the door cannot swing (closed and latched or locked) or when
  /// `min_angle` exceeds pi/2.
  bool push_to(size_t i, double min_angle, double dt);
  /// Kinematic contact of a position-controlled end effector, a sphere of `radius` at `p`
  /// (map frame), with the doors, for the next step: resting on a lever from above it turns the
  /// lever down to where the bar stays under the sphere; pressing the leaf from its push side
  /// opens the leaf just enough to clear the sphere (push_to, within `dt`) unless the door is
  /// held. Returns the first door touched.
  EffectorDoorContact effector_contact(const Eigen::Vector3d& p, double radius, double dt);
  /// True when door `i` can swing (not held by its latch or lock).
  bool free_to_swing(size_t i) const;

  /// Optional obstacle test: blocked(i, angle) true means the leaf of door `i` cannot be at
  /// `angle` (e.g. the base stands there); the leaf then stops where it was.
  void set_leaf_blocker(std::function<bool(size_t, double)> blocked) { blocked_ = std::move(blocked); }

  /// Advance by `dt` seconds in whole fixed steps (a remainder carries over to the next call),
  /// then clear the applied forces. Throws std::invalid_argument for dt outside (0, 10].
  void step(double dt);

  DoorState state(size_t i) const;
  size_t size() const { return states_.size(); }
  /// Doors whose angle or lever changed in the last step() (to update a renderer).
  const std::vector<size_t>& changed_doors() const { return changed_; }
  /// Moment of inertia of the leaf of door `i` about its hinge [kg m^2].
  double inertia(size_t i) const;
  /// The lever on face `side` (+1 or -1) of the leaf of door `i`: the face on the left (+1) or
  /// right (-1) of the direction hinge -> free edge, at the current door and lever angles.
  LeverGeometry lever_geometry(size_t i, double side) const;

private:
  struct Internal
  {
    double velocity = 0.0;
    double torque = 0.0;        ///< accumulated leaf torque for the next step (opening sense)
    double lever_torque = 0.0;  ///< accumulated lever press torque
    double commanded_lever = 0.0;
    double effector_lever = 0.0;  ///< lever angle asked by effector_contact for the next step
    bool held = false;
    double last_torque = 0.0;
  };
  void check_index(size_t i, const char* what) const;
  World& world_;
  DoorDynamicsParams params_;
  std::vector<Internal> states_;
  std::vector<size_t> changed_;
  std::function<bool(size_t, double)> blocked_;
  double remainder_ = 0.0;
};

}  // namespace mantis_sim
