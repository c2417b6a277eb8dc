#include "mantis_sim/base.hpp"

#include <cmath>
#include <stdexcept>

namespace mantis_sim
{

void BaseParams::validate() const
{
  auto bad = [](const std::string& f, const std::string& what) {
    throw std::invalid_argument("BaseParams." + f + ": " + what);
  };
  if (!(radius > 0.05 && radius < 2)) {
    bad("radius", "expected (0.05, 2) m");
  }
  if (!(wheel_separation > 0.05 && wheel_separation < 3)) {
    bad("wheel_separation", "expected (0.05, 3) m");
  }
  if (!(wheel_radius > 0.01 && wheel_radius < 1)) {
    bad("wheel_radius", "expected (0.01, 1) m");
  }
  if (!(max_linear > 0 && max_angular > 0)) {
    bad("max_linear", "limits must be > 0");
  }
  if (!(slip_sigma >= 0 && slip_sigma < 0.5)) {
    bad("slip_sigma", "expected [0, 0.5)");
  }
  if (!(max_step > 1e-4 && max_step < radius)) {
    bad("max_step", "expected (1e-4, radius) m");
  }
}

DiffDriveBase::DiffDriveBase(World& world, const BaseParams& params, const Pose2D& start)
  : world_(world), params_(params), pose_(start), statics_(static_footprints(world)), rng_(params.seed)
{
  params_.validate();
  int door = -1;
  const int hit = collision(start, &door);
  if (hit >= 0 || door >= 0) {
    throw std::invalid_argument("DiffDriveBase: start pose (" + std::to_string(start.x) + ", " +
                                std::to_string(start.y) + ") collides with '" +
                                (door >= 0 ? world.doors[door].id : statics_[hit].id) + "'");
  }
}

int DiffDriveBase::collision(const Pose2D& p, int* door_index) const
{
  const Eigen::Vector2d c(p.x, p.y);
  *door_index = -1;
  for (size_t i = 0; i < statics_.size(); ++i) {
    if (statics_[i].distance(c) < params_.radius) {
      return static_cast<int>(i);
    }
  }
  for (size_t i = 0; i < world_.doors.size(); ++i) {
    if (door_leaf_footprint(world_, i, world_.doors[i].open_angle).distance(c) < params_.radius) {
      *door_index = static_cast<int>(i);
      return -1;
    }
  }
  return -1;
}

bool DiffDriveBase::is_free(const Pose2D& p) const
{
  int door = -1;
  return collision(p, &door) < 0 && door < 0;
}

bool DiffDriveBase::leaf_blocked(size_t door_index, double angle) const
{
  return door_leaf_footprint(world_, door_index, angle).distance(Eigen::Vector2d(pose_.x, pose_.y)) <
         params_.radius;
}

BaseStepResult DiffDriveBase::step(const Twist2D& cmd, double dt)
{
  if (!(dt > 0 && dt < 10)) {
    throw std::invalid_argument("DiffDriveBase::step: dt must be in (0, 10) s, got " + std::to_string(dt));
  }
  if (!std::isfinite(cmd.linear) || !std::isfinite(cmd.angular)) {
    throw std::invalid_argument("DiffDriveBase::step: non-finite command");
  }
  BaseStepResult res;
  const double v = std::clamp(cmd.linear, -params_.max_linear, params_.max_linear);
  const double w = std::clamp(cmd.angular, -params_.max_angular, params_.max_angular);
  const double travel = std::max(std::abs(v) * dt, std::abs(w) * dt * params_.radius);
  const int steps = std::max(1, static_cast<int>(std::ceil(travel / params_.max_step)));
  const double h = dt / steps;
  const Pose2D before = pose_;
  for (int k = 0; k < steps; ++k) {
    Pose2D next = pose_;
    const double mid_yaw = pose_.yaw + 0.5 * w * h;
    next.x += v * h * std::cos(mid_yaw);
    next.y += v * h * std::sin(mid_yaw);
    next.yaw = std::remainder(pose_.yaw + w * h, 2 * M_PI);
    int door = -1;
    const int hit = collision(next, &door);
    if (hit >= 0) {
      res.contact = true;
      res.contact_id = statics_[hit].id;
      res.contact_kind = statics_[hit].kind;
      break;
    }
    if (door >= 0) {
      Door& d = world_.doors[door];
      const DoorGeometry g = door_geometry(world_, d);
      // A push moves the base in the direction the leaf opens into (from the push side, or
      // following the leaf through the doorway); pulling is not possible with the base.
      const Eigen::Vector2d motion(next.x - pose_.x, next.y - pose_.y);
      const bool pushing = motion.dot(g.wall_normal * g.opening_side) > 0;
      bool opened = false;
      const bool can_swing = doors_ ? doors_->free_to_swing(static_cast<size_t>(door)) : (!d.latched && !d.locked);
      if (can_swing && pushing) {
        const Eigen::Vector2d c(next.x, next.y);
        constexpr int kSteps = 360;  // 0.25 deg
        const int first = static_cast<int>(std::ceil(d.open_angle / (M_PI / 2) * kSteps));
        for (int j = first; j <= kSteps; ++j) {
          const double a = std::max(d.open_angle, M_PI / 2 * j / kSteps);
          if (door_leaf_footprint(world_, door, a).distance(c) >= params_.radius) {
            if (doors_) {
              doors_->push_to(static_cast<size_t>(door), a, h);
            } else {
              d.open_angle = a;
            }
            opened = true;
            break;
          }
        }
      }
      if (!opened) {
        res.contact = true;
        res.contact_id = d.id;
        res.contact_kind = "door";
        break;
      }
      res.pushed_door = door;
      res.door_angle = d.open_angle;
    }
    pose_ = next;
  }
  // Wheel odometry from the executed motion, with slip noise on each wheel.
  const double dyaw = std::remainder(pose_.yaw - before.yaw, 2 * M_PI);
  const Eigen::Vector2d dp(pose_.x - before.x, pose_.y - before.y);
  const double heading = before.yaw + 0.5 * dyaw;
  const double ds = dp.dot(Eigen::Vector2d(std::cos(heading), std::sin(heading)));
  std::normal_distribution<double> N(0.0, 1.0);
  const double dl = (ds - dyaw * params_.wheel_separation / 2) * (1.0 + params_.slip_sigma * N(rng_));
  const double dr = (ds + dyaw * params_.wheel_separation / 2) * (1.0 + params_.slip_sigma * N(rng_));
  odom_.left_wheel += dl / params_.wheel_radius;
  odom_.right_wheel += dr / params_.wheel_radius;
  const double ods = (dl + dr) / 2;
  const double odyaw = (dr - dl) / params_.wheel_separation;
  const double oh = odom_.pose.yaw + 0.5 * odyaw;
  odom_.pose.x += ods * std::cos(oh);
  odom_.pose.y += ods * std::sin(oh);
  odom_.pose.yaw = std::remainder(odom_.pose.yaw + odyaw, 2 * M_PI);
  odom_.twist = {ods / dt, odyaw / dt};
  return res;
}

}  // namespace mantis_sim
