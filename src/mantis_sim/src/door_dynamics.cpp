#include "mantis_sim/door_dynamics.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mantis_sim
{

namespace
{
constexpr double kMaxOpenAngle = M_PI / 2.0;
}

void DoorDynamicsParams::validate() const
{
  if (!(time_step >= 1e-5 && time_step <= 0.05)) {
    throw std::invalid_argument("DoorDynamicsParams.time_step: expected [1e-5, 0.05] s, got " +
                                std::to_string(time_step));
  }
}

DoorDynamics::DoorDynamics(World& world, const DoorDynamicsParams& params)
  : world_(world), params_(params), states_(world.doors.size())
{
  params_.validate();
  for (size_t i = 0; i < world_.doors.size(); ++i) {
    const Door& d = world_.doors[i];
    const std::string p = "DoorDynamics: door '" + d.id + "': ";
    if (!(d.mass > 0.0) || !(d.hinge_damping >= 0.0) || !(d.handle.stiffness > 0.0)) {
      throw std::invalid_argument(p + "mass and handle.stiffness must be > 0 and hinge_damping >= 0");
    }
    if (!(d.open_angle >= 0.0 && d.open_angle <= kMaxOpenAngle + 1e-9)) {
      throw std::invalid_argument(p + "open_angle must be in [0, pi/2], got " + std::to_string(d.open_angle));
    }
    door_geometry(world_, d);  // throws for an unknown doorway or wall
  }
}

void DoorDynamics::check_index(size_t i, const char* what) const
{
  if (i >= states_.size()) {
    throw std::out_of_range(std::string("DoorDynamics::") + what + ": door index " + std::to_string(i) + " >= " +
                            std::to_string(states_.size()));
  }
}

double DoorDynamics::inertia(size_t i) const
{
  check_index(i, "inertia");
  const Door& d = world_.doors[i];
  const double w = door_geometry(world_, d).width;
  return d.mass * w * w / 3.0;
}

void DoorDynamics::apply_leaf_force(size_t i, const Eigen::Vector3d& point, const Eigen::Vector3d& force)
{
  check_index(i, "apply_leaf_force");
  if (!point.allFinite() || !force.allFinite()) {
    throw std::invalid_argument("DoorDynamics::apply_leaf_force: non-finite point or force");
  }
  const DoorGeometry g = door_geometry(world_, world_.doors[i]);
  const Eigen::Vector2d r = point.head<2>() - g.hinge;
  const double tau_z = r.x() * force.y() - r.y() * force.x();  // counter-clockwise torque about +z
  states_[i].torque += g.swing_sign * tau_z;                     // opening sense
}

LeverGeometry DoorDynamics::lever_geometry(size_t i, double side) const
{
  check_index(i, "lever_geometry");
  if (side != 1.0 && side != -1.0) {
    throw std::invalid_argument("DoorDynamics::lever_geometry: side must be +1 or -1");
  }
  const Door& d = world_.doors[i];
  const DoorGeometry g = door_geometry(world_, d);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(g.leaf_yaw(d.open_angle), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d origin(g.hinge.x(), g.hinge.y(), 0.0);
  const DoorHandle& h = d.handle;
  // Leaf frame as in the handle mesh: x hinge -> free edge, y leaf normal, z up; the lever
  // points from its axis towards the hinge and turns down by the lever angle.
  LeverGeometry lg;
  lg.pivot = origin + R * Eigen::Vector3d(g.width - h.edge_offset, side * (d.thickness / 2 + h.standoff), h.height);
  lg.direction = R * Eigen::Vector3d(-std::cos(d.lever_angle), 0.0, -std::sin(d.lever_angle));
  lg.length = h.length;
  lg.radius = h.diameter / 2;
  return lg;
}

void DoorDynamics::apply_handle_force(size_t i, const Eigen::Vector3d& point, const Eigen::Vector3d& force)
{
  check_index(i, "apply_handle_force");
  if (!point.allFinite() || !force.allFinite()) {
    throw std::invalid_argument("DoorDynamics::apply_handle_force: non-finite point or force");
  }
  // Both levers share the spindle; its axis is the leaf normal. Pressing down is the sense
  // that turns the lever direction towards -z.
  const LeverGeometry lg = lever_geometry(i, 1.0);
  // Spindle axis (unit, horizontal) oriented so that a positive torque about it turns the
  // lever direction towards -z (lever x (-z) is the sense of a downward push on the lever).
  const Eigen::Vector3d horizontal_dir(lg.direction.x(), lg.direction.y(), 0.0);
  const Eigen::Vector3d axis = horizontal_dir.cross(-Eigen::Vector3d::UnitZ()).normalized();
  // Lever arm: the point relative to the spindle (projected onto the plane normal to the axis).
  Eigen::Vector3d r = point - lg.pivot;
  r -= axis * axis.dot(r);
  states_[i].lever_torque += r.cross(force).dot(axis);
}

void DoorDynamics::command_lever(size_t i, double lever_angle)
{
  check_index(i, "command_lever");
  if (!(lever_angle >= 0.0 && lever_angle <= kMaxLeverAngle)) {
    throw std::invalid_argument("DoorDynamics::command_lever: lever_angle must be in [0, " +
                                std::to_string(kMaxLeverAngle) + "] rad, got " + std::to_string(lever_angle));
  }
  states_[i].commanded_lever = lever_angle;
}

bool DoorDynamics::free_to_swing(size_t i) const
{
  check_index(i, "free_to_swing");
  const Door& d = world_.doors[i];
  const bool closed = d.open_angle <= 0.0;
  return !(closed && (d.latched || d.locked));
}

bool DoorDynamics::push_to(size_t i, double min_angle, double dt)
{
  check_index(i, "push_to");
  if (!(dt > 0.0) || !std::isfinite(min_angle)) {
    throw std::invalid_argument("DoorDynamics::push_to: dt must be > 0 and min_angle finite");
  }
  Door& d = world_.doors[i];
  if (!free_to_swing(i) || min_angle > kMaxOpenAngle + 1e-12) {
    return false;
  }
  if (min_angle > d.open_angle) {
    states_[i].velocity = std::max(states_[i].velocity, (min_angle - d.open_angle) / dt);
    d.open_angle = std::min(min_angle, kMaxOpenAngle);
  }
  return true;
}

EffectorDoorContact DoorDynamics::effector_contact(const Eigen::Vector3d& p, double radius, double dt)
{
  if (!p.allFinite() || !(radius >= 0.0) || !(dt > 0.0)) {
    throw std::invalid_argument("DoorDynamics::effector_contact: point must be finite, radius >= 0, dt > 0");
  }
  EffectorDoorContact out;
  for (size_t i = 0; i < states_.size(); ++i) {
    const Door& d = world_.doors[i];
    // Levers: the bar at distance s from the spindle lies at height pivot.z - s sin(theta).
    for (double side : {1.0, -1.0}) {
      const LeverGeometry lg = lever_geometry(i, side);
      const Eigen::Vector3d h = Eigen::Vector3d(lg.direction.x(), lg.direction.y(), 0.0).normalized();
      const Eigen::Vector3d rel = p - lg.pivot;
      const double s = rel.dot(h);
      const Eigen::Vector3d lateral = rel - s * h - rel.z() * Eigen::Vector3d::UnitZ();
      if (s < lg.radius || s > lg.length || lateral.norm() > lg.radius + radius) {
        continue;
      }
      const double need = (lg.pivot.z() + lg.radius + radius - p.z()) / s;  // sin(theta) that clears the sphere
      if (need <= 0.0 || need > std::sin(kMaxLeverAngle) + (2 * lg.radius + radius) / s) {
        continue;  // above the lever, or below it (not pressing from above)
      }
      const double theta = std::asin(std::min(need, std::sin(kMaxLeverAngle)));
      states_[i].effector_lever = std::max(states_[i].effector_lever, theta);
      if (out.door < 0) {
        out.door = static_cast<int>(i);
        out.on_lever = true;
        out.lever_angle = theta;
        out.lever_at_stop = need > std::sin(kMaxLeverAngle);
      }
    }
    // Leaf: the sphere in the leaf frame (x hinge -> free edge, y = leaf normal).
    const DoorGeometry g = door_geometry(world_, d);
    const double yaw = g.leaf_yaw(d.open_angle);
    const Eigen::Vector2d r2 = p.head<2>() - g.hinge;
    const double x = std::cos(yaw) * r2.x() + std::sin(yaw) * r2.y();
    const double y = -std::sin(yaw) * r2.x() + std::cos(yaw) * r2.y();
    const double clearance = d.thickness / 2 + radius;
    if (x < 0.0 || x > g.width || p.z() > g.height + radius || std::abs(y) >= clearance) {
      continue;
    }
    // Opening turns the leaf towards +y (swing_sign +1) or -y: the push side is the other one.
    const double y_push = -g.swing_sign * y;  // > 0 on the push side
    if (y_push < 0.0) {
      continue;
    }
    const double rho = std::hypot(x, y);
    const double behind = std::atan2(y_push, x);  // how far behind the leaf face the centre is
    const double target = d.open_angle + std::asin(std::min(1.0, clearance / rho)) - behind;
    if (out.door < 0 || out.door == static_cast<int>(i)) {
      out.door = static_cast<int>(i);
      out.on_leaf = true;
      const double before = d.open_angle;
      out.pushed = push_to(i, target, dt) && world_.doors[i].open_angle > before;
    }
  }
  return out;
}

DoorState DoorDynamics::state(size_t i) const
{
  check_index(i, "state");
  const Door& d = world_.doors[i];
  DoorState s;
  s.angle = d.open_angle;
  s.velocity = states_[i].velocity;
  s.lever_angle = d.lever_angle;
  s.latched = d.latched;
  s.locked = d.locked;
  s.held = states_[i].held;
  s.applied_torque = states_[i].last_torque;
  return s;
}

void DoorDynamics::step(double dt)
{
  if (!(dt > 0.0 && dt <= 10.0)) {
    throw std::invalid_argument("DoorDynamics::step: dt must be in (0, 10] s, got " + std::to_string(dt));
  }
  changed_.clear();
  remainder_ += dt;
  const double h = params_.time_step;
  // Whole fixed steps; the tolerance keeps e.g. 20 x 0.001 s from losing a step to rounding.
  const long n = static_cast<long>(std::floor(remainder_ / h + 1e-9));
  remainder_ = std::max(0.0, remainder_ - static_cast<double>(n) * h);
  for (size_t i = 0; i < states_.size(); ++i) {
    Door& d = world_.doors[i];
    Internal& st = states_[i];
    const double angle_before = d.open_angle;
    const double lever_before = d.lever_angle;
    // Quasi-static lever: the spring balances the press torque; a commanded angle holds it at least there.
    const double pressed = std::max(0.0, st.lever_torque) / d.handle.stiffness;
    d.lever_angle = std::clamp(std::max({pressed, st.commanded_lever, st.effector_lever}), 0.0, kMaxLeverAngle);
    if (!d.locked && d.latched && d.lever_angle >= d.latch_release_angle) {
      d.latched = false;
    }
    const double I = inertia(i);
    st.held = false;
    for (long k = 0; k < n; ++k) {
      if (!free_to_swing(i)) {
        // Closed and held by the latch or lock: the frame takes any torque.
        st.velocity = 0.0;
        st.held = st.held || st.torque > 0.0;
        break;
      }
      // Implicit in the damping term (stable for any damping), explicit in the applied torque.
      st.velocity = (st.velocity + h * st.torque / I) / (1.0 + h * d.hinge_damping / I);
      double next = d.open_angle + h * st.velocity;
      if (next <= 0.0) {  // door frame stop
        next = 0.0;
        st.velocity = std::max(0.0, st.velocity);
        if (st.torque <= 0.0) {
          st.velocity = 0.0;
        }
      } else if (next >= kMaxOpenAngle) {  // wall stop
        next = kMaxOpenAngle;
        st.velocity = std::min(0.0, st.velocity);
      }
      if (blocked_ && next != d.open_angle && blocked_(i, next)) {
        st.velocity = 0.0;
        break;
      }
      d.open_angle = next;
    }
    st.last_torque = st.torque;
    st.torque = 0.0;
    st.lever_torque = 0.0;
    st.effector_lever = 0.0;
    if (d.open_angle != angle_before || d.lever_angle != lever_before) {
      changed_.push_back(i);
    }
  }
}

}  // namespace mantis_sim
