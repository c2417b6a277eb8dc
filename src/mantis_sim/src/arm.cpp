#include "mantis_sim/arm.hpp"

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mantis_sim
{

namespace
{
Eigen::Isometry3d to_isometry(const urdf::Pose& p)
{
  double x = 0, y = 0, z = 0, w = 1;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}
}  // namespace

ArmModel ArmModel::from_urdf_file(const std::string& path, const std::string& tip_link)
{
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read URDF file '" + path + "'");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return from_urdf_string(ss.str(), path, tip_link);
}

ArmModel ArmModel::from_urdf_string(const std::string& xml, const std::string& source, const std::string& tip_link)
{
  const urdf::ModelInterfaceSharedPtr urdf_model = urdf::parseURDF(xml);
  if (!urdf_model) {
    throw std::invalid_argument(source + ": not a valid URDF document (urdfdom could not parse it)");
  }
  const auto fail = [&](const std::string& what) { throw std::invalid_argument(source + ": " + what); };
  ArmModel m;
  m.robot_name_ = urdf_model->getName();
  const urdf::LinkConstSharedPtr root = urdf_model->getRoot();
  if (!root) {
    fail("no root link");
  }
  m.root_link_ = root->name;
  m.tip_link_ = tip_link;
  urdf::LinkConstSharedPtr link = urdf_model->getLink(tip_link);
  if (!link) {
    fail("tip link '" + tip_link + "' not found");
  }
  // Walk from the tip up to the root, then reverse.
  std::vector<urdf::LinkConstSharedPtr> chain;
  while (link) {
    chain.push_back(link);
    link = link->getParent();
  }
  std::reverse(chain.begin(), chain.end());
  for (size_t i = 1; i < chain.size(); ++i) {
    const urdf::JointConstSharedPtr j = chain[i]->parent_joint;
    Segment s;
    s.origin = to_isometry(j->parent_to_joint_origin_transform);
    s.child_link = chain[i]->name;
    if (j->type == urdf::Joint::REVOLUTE) {
      if (!j->limits) {
        fail("joint '" + j->name + "': revolute joint without <limit>");
      }
      ArmJointInfo info;
      info.name = j->name;
      info.parent_link = j->parent_link_name;
      info.child_link = j->child_link_name;
      info.origin = s.origin;
      info.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
      if (!(info.axis.norm() > 1e-9)) {
        fail("joint '" + j->name + "': zero axis");
      }
      info.axis.normalize();
      info.lower = j->limits->lower;
      info.upper = j->limits->upper;
      info.max_velocity = j->limits->velocity;
      info.max_effort = j->limits->effort;
      if (!(info.lower < info.upper)) {
        fail("joint '" + j->name + "': limit lower (" + std::to_string(info.lower) + ") must be < upper (" +
             std::to_string(info.upper) + ")");
      }
      if (!(info.max_velocity > 0)) {
        fail("joint '" + j->name + "': limit velocity must be > 0");
      }
      s.axis = info.axis;
      s.q_index = static_cast<int>(m.joints_.size());
      m.joints_.push_back(info);
    } else if (j->type != urdf::Joint::FIXED) {
      fail("joint '" + j->name + "': only revolute and fixed joints are supported in the arm chain");
    }
    m.segments_.push_back(s);
    for (const urdf::CollisionSharedPtr& c : chain[i]->collision_array) {
      if (!c || !c->geometry) {
        continue;
      }
      LinkCollision lc;
      lc.link = chain[i]->name;
      lc.origin = to_isometry(c->origin);
      switch (c->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto* b = dynamic_cast<const urdf::Box*>(c->geometry.get());
          lc.shape = "box";
          lc.size = Eigen::Vector3d(b->dim.x, b->dim.y, b->dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto* cy = dynamic_cast<const urdf::Cylinder*>(c->geometry.get());
          lc.shape = "cylinder";
          lc.size = Eigen::Vector3d(cy->radius, cy->length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto* sp = dynamic_cast<const urdf::Sphere*>(c->geometry.get());
          lc.shape = "sphere";
          lc.size = Eigen::Vector3d(sp->radius, 0.0, 0.0);
          break;
        }
        default:
          fail("link '" + lc.link + "': mesh collision geometry is not supported (use box, cylinder or sphere)");
      }
      if (!(lc.size.x() > 0) || (lc.shape != "sphere" && !(lc.size.y() > 0))) {
        fail("link '" + lc.link + "': collision " + lc.shape + " with non-positive size");
      }
      m.collisions_.push_back(lc);
    }
  }
  if (m.joints_.empty()) {
    fail("no revolute joint between '" + m.root_link_ + "' and '" + tip_link + "'");
  }
  return m;
}

std::vector<std::string> ArmModel::joint_names() const
{
  std::vector<std::string> names;
  for (const ArmJointInfo& j : joints_) {
    names.push_back(j.name);
  }
  return names;
}

int ArmModel::joint_index(const std::string& name) const
{
  for (size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

std::map<std::string, Eigen::Isometry3d> ArmModel::link_poses(const std::vector<double>& q) const
{
  if (q.size() != joints_.size()) {
    throw std::invalid_argument("ArmModel::link_poses: expected " + std::to_string(joints_.size()) +
                                " joint positions, got " + std::to_string(q.size()));
  }
  for (size_t i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) {
      throw std::invalid_argument("ArmModel::link_poses: joint '" + joints_[i].name + "' position is not finite");
    }
  }
  std::map<std::string, Eigen::Isometry3d> poses;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  poses[root_link_] = T;
  for (const Segment& s : segments_) {
    T = T * s.origin;
    if (s.q_index >= 0) {
      T = T * Eigen::Isometry3d(Eigen::AngleAxisd(q[static_cast<size_t>(s.q_index)], s.axis));
    }
    poses[s.child_link] = T;
  }
  return poses;
}

Eigen::Isometry3d ArmModel::tip_pose(const std::vector<double>& q) const
{
  return link_poses(q).at(tip_link_);
}

void ArmControllerParams::validate() const
{
  if (!(max_acceleration > 0 && max_acceleration < 1e4)) {
    throw std::invalid_argument("ArmControllerParams.max_acceleration: expected (0, 1e4) rad/s^2, got " +
                                std::to_string(max_acceleration));
  }
  if (!(goal_tolerance > 0 && goal_tolerance < 0.5)) {
    throw std::invalid_argument("ArmControllerParams.goal_tolerance: expected (0, 0.5) rad, got " +
                                std::to_string(goal_tolerance));
  }
}

ArmController::ArmController(const ArmModel& model, const ArmControllerParams& params, const std::vector<double>& q0)
  : model_(model), params_(params), q_(q0), v_(q0.size(), 0.0)
{
  params_.validate();
  const auto& J = model_.joints();
  if (q0.size() != J.size()) {
    throw std::invalid_argument("ArmController: initial position has " + std::to_string(q0.size()) +
                                " values, the arm has " + std::to_string(J.size()) + " joints");
  }
  for (size_t i = 0; i < J.size(); ++i) {
    if (!(q0[i] >= J[i].lower && q0[i] <= J[i].upper)) {
      throw std::invalid_argument("ArmController: initial position of '" + J[i].name + "' (" +
                                  std::to_string(q0[i]) + ") is outside [" + std::to_string(J[i].lower) + ", " +
                                  std::to_string(J[i].upper) + "]");
    }
  }
}

void ArmController::set_trajectory(const ArmTrajectory& trajectory)
{
  const auto& J = model_.joints();
  std::vector<int> index;
  std::set<std::string> seen;
  for (const std::string& n : trajectory.joint_names) {
    const int k = model_.joint_index(n);
    if (k < 0) {
      throw std::invalid_argument("ArmController::set_trajectory: unknown joint '" + n + "'");
    }
    if (!seen.insert(n).second) {
      throw std::invalid_argument("ArmController::set_trajectory: joint '" + n + "' listed twice");
    }
    index.push_back(k);
  }
  std::vector<double> times;
  std::vector<std::vector<double>> points;
  int clamped = 0;
  std::vector<double> last = q_;
  double prev_t = 0.0;
  for (size_t p = 0; p < trajectory.points.size(); ++p) {
    const ArmTrajectoryPoint& pt = trajectory.points[p];
    const std::string where = "ArmController::set_trajectory: point " + std::to_string(p);
    if (pt.positions.size() != index.size()) {
      throw std::invalid_argument(where + " has " + std::to_string(pt.positions.size()) + " positions for " +
                                  std::to_string(index.size()) + " joint names");
    }
    if (!std::isfinite(pt.time_from_start) || pt.time_from_start < 0 || (p > 0 && !(pt.time_from_start > prev_t))) {
      throw std::invalid_argument(where + ": time_from_start must be finite, >= 0 and increasing");
    }
    prev_t = pt.time_from_start;
    std::vector<double> full = last;  // joints not named hold their previous value
    bool was_clamped = false;
    for (size_t k = 0; k < index.size(); ++k) {
      const double v = pt.positions[k];
      if (!std::isfinite(v)) {
        throw std::invalid_argument(where + ": position of '" + trajectory.joint_names[k] + "' is not finite");
      }
      const ArmJointInfo& j = J[static_cast<size_t>(index[k])];
      const double c = std::clamp(v, j.lower, j.upper);
      was_clamped = was_clamped || c != v;
      full[static_cast<size_t>(index[k])] = c;
    }
    clamped += was_clamped ? 1 : 0;
    times.push_back(pt.time_from_start);
    points.push_back(full);
    last = full;
  }
  clamped_points_ = clamped;
  start_ = q_;
  times_ = std::move(times);
  waypoints_ = std::move(points);
  t_ = 0.0;
  active_ = !waypoints_.empty();
}

void ArmController::stop()
{
  start_ = q_;
  times_ = {0.0};
  waypoints_ = {q_};
  t_ = 0.0;
  active_ = true;
}

std::vector<double> ArmController::desired(double t) const
{
  // Piecewise linear through (0, start), (t_0, p_0), ..., holding the last point.
  double t0 = 0.0;
  const std::vector<double>* a = &start_;
  for (size_t p = 0; p < times_.size(); ++p) {
    if (t <= times_[p]) {
      const double span = times_[p] - t0;
      const double s = span > 0 ? std::clamp((t - t0) / span, 0.0, 1.0) : 1.0;
      std::vector<double> out(a->size());
      for (size_t i = 0; i < out.size(); ++i) {
        out[i] = (*a)[i] + s * (waypoints_[p][i] - (*a)[i]);
      }
      return out;
    }
    t0 = times_[p];
    a = &waypoints_[p];
  }
  return waypoints_.back();
}

double ArmController::stop_point(double t, size_t i) const
{
  // The waypoint where joint i next stops or turns: the end of the run of segments, from the
  // one containing t, that move it in the same direction.
  size_t p = 0;
  while (p + 1 < times_.size() && t > times_[p]) {
    ++p;
  }
  const auto sign = [](double x) { return (x > 0) - (x < 0); };
  const double from = p == 0 ? start_[i] : waypoints_[p - 1][i];
  const int dir = sign(waypoints_[p][i] - from);
  while (dir != 0 && p + 1 < times_.size() && sign(waypoints_[p + 1][i] - waypoints_[p][i]) == dir) {
    ++p;
  }
  return waypoints_[p][i];
}

ArmStepReport ArmController::step(double dt)
{
  if (!(dt > 0 && dt <= 1.0)) {
    throw std::invalid_argument("ArmController::step: dt must be in (0, 1] s, got " + std::to_string(dt));
  }
  const auto& J = model_.joints();
  const size_t n = J.size();
  ArmStepReport r;
  r.velocity_limited.assign(n, false);
  r.acceleration_limited.assign(n, false);
  r.position_clamped.assign(n, false);
  r.active = active_;
  std::vector<double> target = q_;
  if (active_) {
    t_ += dt;
    target = desired(t_);
  }
  const double a_max = params_.max_acceleration;
  for (size_t i = 0; i < n; ++i) {
    const double e = target[i] - q_[i];
    double v_want = active_ ? e / dt : 0.0;
    if (std::abs(v_want) > J[i].max_velocity) {
      r.velocity_limited[i] = true;
      v_want = std::copysign(J[i].max_velocity, v_want);
    }
    // Towards the end of the trajectory: no faster than the speed from which the joint can
    // still stop there with the acceleration limit.
    const double e_final = (active_ ? stop_point(t_, i) : q_[i]) - q_[i];
    const double v_brake = std::sqrt(2.0 * a_max * std::abs(e_final));
    if (v_want * e_final >= 0.0 && std::abs(v_want) > v_brake) {
      v_want = std::copysign(v_brake, v_want);
    }
    double v_new = v_want;
    if (std::abs(v_new - v_[i]) > a_max * dt + 1e-12) {
      r.acceleration_limited[i] = true;
      v_new = v_[i] + std::copysign(a_max * dt, v_new - v_[i]);
    }
    double q_new = q_[i] + 0.5 * (v_[i] + v_new) * dt;
    if (q_new < J[i].lower || q_new > J[i].upper) {
      q_new = std::clamp(q_new, J[i].lower, J[i].upper);
      v_new = 0.0;
      r.position_clamped[i] = true;
    }
    q_[i] = q_new;
    v_[i] = v_new;
    r.max_tracking_error = std::max(r.max_tracking_error, std::abs(target[i] - q_[i]));
  }
  if (active_ && t_ >= times_.back()) {
    bool done = true;
    for (size_t i = 0; i < n; ++i) {
      done = done && std::abs(waypoints_.back()[i] - q_[i]) <= params_.goal_tolerance &&
             std::abs(v_[i]) <= params_.goal_tolerance / dt;
    }
    if (done) {
      active_ = false;
      r.finished = true;
    }
  }
  return r;
}

}  // namespace mantis_sim
