#include "mantis_sim/arm_contacts.hpp"

#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mantis_sim/map_export.hpp"
#include "mantis_sim/objects.hpp"
#include "scene_meshes.hpp"

namespace mantis_sim
{

namespace
{
struct Shape
{
  std::shared_ptr<fcl::CollisionGeometryd> geometry;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();  ///< shape -> map (obstacles) or link (arm)
  double bounding_radius = 0.0;
  std::string id;
  std::string kind;
};

Eigen::Isometry3d planar(const Eigen::Vector3d& center, double yaw)
{
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = center;
  return T;
}

Shape box(const Eigen::Vector3d& half, const Eigen::Isometry3d& T, const std::string& id, const std::string& kind)
{
  Shape s;
  s.geometry = std::make_shared<fcl::Boxd>(2 * half.x(), 2 * half.y(), 2 * half.z());
  s.T = T;
  s.bounding_radius = half.norm();
  s.id = id;
  s.kind = kind;
  return s;
}
}  // namespace

struct ArmCollisionChecker::Impl
{
  const World& world;
  ArmModel model;
  std::vector<Shape> statics;
  std::vector<Shape> links;  ///< T = link -> shape, id = link name
};

ArmCollisionChecker::ArmCollisionChecker(const World& world, const ArmModel& model)
  : impl_(new Impl{world, model, {}, {}})
{
  Impl& I = *impl_;
  for (const Box2D& b : static_footprints(world)) {
    if (b.kind == "wall") {
      const double h = world.wall(b.id).height;
      I.statics.push_back(box({b.half.x(), b.half.y(), h / 2}, planar({b.center.x(), b.center.y(), h / 2}, b.yaw),
                              b.id, "wall"));
    }
  }
  // Lintels above the doorways.
  for (const Doorway& dw : world.doorways) {
    const Wall& w = world.wall(dw.wall);
    if (w.height <= dw.height) {
      continue;
    }
    const Eigen::Vector2d u = (w.end - w.start).normalized();
    const Eigen::Vector2d c = w.start + u * dw.center;
    const double hz = (w.height - dw.height) / 2;
    I.statics.push_back(box({dw.width / 2, w.thickness / 2, hz},
                            planar({c.x(), c.y(), dw.height + hz}, std::atan2(u.y(), u.x())), w.id, "wall"));
  }
  for (const Furniture& f : world.furniture) {
    const Eigen::Isometry3d T_map_f = planar({f.pose.x, f.pose.y, 0.0}, f.pose.yaw);
    for (const auto& [center, half] : detail::furniture_boxes(f)) {
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.translation() = center;
      I.statics.push_back(box(half, T_map_f * T, f.id, "furniture"));
    }
  }
  // Objects on desks and shelves (and pictures on walls): the oriented bounds of their meshes.
  for (const SceneObject& o : world.objects) {
    const auto [lo, hi] = make_object_mesh(o).bounds();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = pose_rotation(o.pose);
    T.translation() = o.pose.position;
    T.translate(((lo + hi) / 2).cast<double>());
    const Eigen::Vector3d half = ((hi - lo) / 2).cast<double>().cwiseMax(Eigen::Vector3d::Constant(1e-4));
    I.statics.push_back(box(half, T, o.id, "object"));
  }
  for (const LinkCollision& c : I.model.collisions()) {
    Shape s;
    s.T = c.origin;
    s.id = c.link;
    if (c.shape == "box") {
      s.geometry = std::make_shared<fcl::Boxd>(c.size.x(), c.size.y(), c.size.z());
      s.bounding_radius = c.size.norm() / 2;
    } else if (c.shape == "cylinder") {
      s.geometry = std::make_shared<fcl::Cylinderd>(c.size.x(), c.size.y());
      s.bounding_radius = std::hypot(c.size.x(), c.size.y() / 2);
    } else if (c.shape == "sphere") {
      s.geometry = std::make_shared<fcl::Sphered>(c.size.x());
      s.bounding_radius = c.size.x();
    } else {
      throw std::invalid_argument("ArmCollisionChecker: link '" + c.link + "': unknown shape '" + c.shape + "'");
    }
    I.links.push_back(s);
  }
}

ArmCollisionChecker::~ArmCollisionChecker() = default;

size_t ArmCollisionChecker::static_obstacle_count() const
{
  return impl_->statics.size();
}

std::vector<ArmContact> ArmCollisionChecker::check(const Eigen::Isometry3d& T_map_base,
                                                   const std::vector<double>& q) const
{
  const Impl& I = *impl_;
  const auto poses = I.model.link_poses(q);
  std::vector<Shape> obstacles = I.statics;
  for (size_t i = 0; i < I.world.doors.size(); ++i) {
    const Door& d = I.world.doors[i];
    const DoorGeometry g = door_geometry(I.world, d);
    const double yaw = g.leaf_yaw(d.open_angle);
    const Eigen::Vector2d c = g.hinge + Eigen::Vector2d(std::cos(yaw), std::sin(yaw)) * (g.width / 2);
    const double z0 = 0.005;
    obstacles.push_back(box({g.width / 2, d.thickness / 2, (g.height - z0) / 2},
                            planar({c.x(), c.y(), (g.height + z0) / 2}, yaw), d.id, "door"));
  }
  std::vector<ArmContact> out;
  const fcl::CollisionRequestd request(1, true);
  for (const Shape& l : I.links) {
    const Eigen::Isometry3d T_map_shape = T_map_base * poses.at(l.id) * l.T;
    for (const Shape& o : obstacles) {
      if ((T_map_shape.translation() - o.T.translation()).norm() > l.bounding_radius + o.bounding_radius) {
        continue;
      }
      fcl::CollisionResultd result;
      if (fcl::collide(l.geometry.get(), T_map_shape, o.geometry.get(), o.T, request, result) == 0) {
        continue;
      }
      const auto dup = std::find_if(out.begin(), out.end(), [&](const ArmContact& c) {
        return c.link == l.id && c.obstacle_id == o.id;
      });
      const fcl::Contactd& contact = result.getContact(0);
      if (dup != out.end()) {
        if (contact.penetration_depth > dup->penetration_depth) {
          dup->position = contact.pos;
          dup->penetration_depth = contact.penetration_depth;
        }
        continue;
      }
      out.push_back(ArmContact{l.id, o.id, o.kind, contact.pos, contact.penetration_depth});
    }
  }
  std::sort(out.begin(), out.end(), [](const ArmContact& a, const ArmContact& b) {
    return a.link != b.link ? a.link < b.link : a.obstacle_id < b.obstacle_id;
  });
  return out;
}

}  // namespace mantis_sim
