#include "mantis_sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mantis_sim
{

const Material& World::material(const std::string& material_name) const
{
  const auto it = materials.find(material_name);
  if (it == materials.end()) {
    throw std::out_of_range("world '" + name + "': unknown material '" + material_name + "'");
  }
  return it->second;
}

const Wall& World::wall(const std::string& id) const
{
  for (const Wall& w : walls) {
    if (w.id == id) {
      return w;
    }
  }
  throw std::out_of_range("world '" + name + "': unknown wall '" + id + "'");
}

const Doorway& World::doorway(const std::string& id) const
{
  for (const Doorway& d : doorways) {
    if (d.id == id) {
      return d;
    }
  }
  throw std::out_of_range("world '" + name + "': unknown doorway '" + id + "'");
}

const Furniture* World::find_furniture(const std::string& id) const
{
  for (const Furniture& f : furniture) {
    if (f.id == id) {
      return &f;
    }
  }
  return nullptr;
}

int World::door_index(const std::string& id) const
{
  for (size_t i = 0; i < doors.size(); ++i) {
    if (doors[i].id == id) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

DoorGeometry door_geometry(const World& world, const Door& door)
{
  const Doorway& dw = world.doorway(door.doorway);
  const Wall& wall = world.wall(dw.wall);
  const Eigen::Vector2d u = (wall.end - wall.start).normalized();
  const Eigen::Vector2d n(-u.y(), u.x());
  DoorGeometry g;
  g.wall_normal = n;
  g.doorway_center = wall.start + u * dw.center;
  g.width = dw.width - 0.01;  // 5 mm clearance at each jamb
  g.height = dw.height - 0.01;
  g.opening_side = door.swing == "positive" ? 1.0 : -1.0;
  const double half = dw.width / 2.0 - 0.005;
  if (door.hinge == "start") {
    g.hinge = g.doorway_center - u * half;
    g.closed_yaw = std::atan2(u.y(), u.x());
    g.swing_sign = g.opening_side;
  } else {
    g.hinge = g.doorway_center + u * half;
    g.closed_yaw = std::atan2(-u.y(), -u.x());
    g.swing_sign = -g.opening_side;
  }
  return g;
}

bool press_door_handle(World& world, size_t door_index, double lever_angle)
{
  if (door_index >= world.doors.size()) {
    throw std::out_of_range("press_door_handle: door index " + std::to_string(door_index) + " >= " +
                            std::to_string(world.doors.size()));
  }
  if (!(lever_angle >= 0.0 && lever_angle <= kMaxLeverAngle)) {
    throw std::invalid_argument("press_door_handle: lever_angle must be in [0, " + std::to_string(kMaxLeverAngle) +
                                "] rad, got " + std::to_string(lever_angle));
  }
  Door& d = world.doors[door_index];
  d.lever_angle = lever_angle;
  if (lever_angle >= d.latch_release_angle && !d.locked) {
    d.latched = false;
  }
  return !d.latched && !d.locked;
}

double furniture_top_height(const Furniture& f)
{
  if (f.type == "chair") {
    return std::min(0.46, f.size.z());  // seat height
  }
  return f.size.z();
}

}  // namespace mantis_sim
