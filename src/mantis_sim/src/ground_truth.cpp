#include "mantis_sim/ground_truth.hpp"

namespace mantis_sim::evaluation
{
namespace
{

ObjectTruth truth_of(const World& w, const SceneObject& o)
{
  ObjectTruth t{o.id, o.object_class, o.pose, o.support, ""};
  for (const Room& r : w.rooms) {
    const Eigen::Vector3d& p = o.pose.position;
    if (p.x() >= r.min.x() && p.x() <= r.max.x() && p.y() >= r.min.y() && p.y() <= r.max.y()) {
      t.room = r.id;
      break;
    }
  }
  return t;
}

}  // namespace

GroundTruth ground_truth(const World& world, const Pose2D& robot, const RenderResult* render)
{
  GroundTruth g;
  g.robot = robot;
  for (const SceneObject& o : world.objects) {
    g.objects.push_back(truth_of(world, o));
  }
  for (const Door& d : world.doors) {
    g.doors.push_back(DoorTruth{d.id, d.open_angle, d.latched, d.locked});
  }
  if (render) {
    g.boxes = render->boxes;
  }
  return g;
}

std::vector<ObjectTruth> objects_of_class(const World& world, const std::string& object_class)
{
  std::vector<ObjectTruth> out;
  for (const SceneObject& o : world.objects) {
    if (o.object_class == object_class) {
      out.push_back(truth_of(world, o));
    }
  }
  return out;
}

}  // namespace mantis_sim::evaluation
