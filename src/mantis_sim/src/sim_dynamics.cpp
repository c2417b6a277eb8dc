#include "mantis_sim/sim_dynamics.hpp"

#include <algorithm>

#include "mantis_sim/camera.hpp"

namespace mantis_sim
{

namespace
{
std::vector<double> rest_position(const ArmModel& m)
{
  std::vector<double> q;
  for (const ArmJointInfo& j : m.joints()) {
    q.push_back(std::clamp(0.0, j.lower, j.upper));
  }
  return q;
}
}  // namespace

SimDynamics::SimDynamics(World& world, const BaseParams& base_params, const Pose2D& start, const ArmModel& arm_model,
                         const ArmControllerParams& arm_params, const DoorDynamicsParams& door_params)
  : world_(world),
    base_params_(base_params),
    base_(std::make_unique<DiffDriveBase>(world, base_params, start)),
    doors_(world, door_params),
    arm_(arm_model, arm_params, rest_position(arm_model)),
    checker_(world, arm_model)
{
  attach_base();
}

SimDynamics::~SimDynamics() = default;

void SimDynamics::attach_base()
{
  base_->set_door_dynamics(&doors_);
  doors_.set_leaf_blocker([this](size_t i, double angle) { return base_->leaf_blocked(i, angle); });
}

void SimDynamics::reset_base(const Pose2D& pose)
{
  base_ = std::make_unique<DiffDriveBase>(world_, base_params_, pose);
  attach_base();
}

SimStepReport SimDynamics::step(const Twist2D& cmd, double dt)
{
  SimStepReport r;
  std::vector<double> angles_before;
  for (const Door& d : world_.doors) {
    angles_before.push_back(d.open_angle);
  }
  r.base = base_->step(cmd, dt);
  r.arm = arm_.step(dt);
  const Pose2D& p = base_->pose();
  const Eigen::Isometry3d T_map_base = base_pose_to_isometry(p.x, p.y, p.yaw);
  const Eigen::Vector3d effector = T_map_base * arm_.model().tip_pose(arm_.positions()).translation();
  r.effector = doors_.effector_contact(effector, kEffectorRadius, dt);
  doors_.step(dt);
  // Doors moved by the base push or by their own dynamics.
  r.changed_doors = doors_.changed_doors();
  for (size_t i = 0; i < world_.doors.size(); ++i) {
    if (world_.doors[i].open_angle != angles_before[i] &&
        std::find(r.changed_doors.begin(), r.changed_doors.end(), i) == r.changed_doors.end()) {
      r.changed_doors.push_back(i);
    }
  }
  std::sort(r.changed_doors.begin(), r.changed_doors.end());
  if (r.base.contact) {
    r.contacts.push_back(SimContact{"base", r.base.contact_id, r.base.contact_kind, {p.x, p.y, 0.0}, 0.0});
  }
  if (r.effector.on_lever) {
    r.contacts.push_back(SimContact{arm_.model().tip_link(), world_.doors[static_cast<size_t>(r.effector.door)].id,
                                    "door_handle", effector, 0.0});
  }
  for (const ArmContact& c : checker_.check(T_map_base, arm_.positions())) {
    r.contacts.push_back(SimContact{c.link, c.obstacle_id, c.obstacle_kind, c.position, c.penetration_depth});
  }
  return r;
}

}  // namespace mantis_sim
