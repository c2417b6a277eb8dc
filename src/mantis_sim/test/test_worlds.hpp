// Small hand-built worlds with known geometry for the tests.
#pragma once

#include <cmath>

#include "mantis_sim/world.hpp"

namespace mantis_sim::test
{

inline Material make_material(const std::string& name, double albedo, double laser, double specular = 0.0)
{
  Material m;
  m.name = name;
  m.albedo = Eigen::Vector3d::Constant(albedo);
  m.laser_reflectance = laser;
  m.specular = specular;
  return m;
}

/// A closed room [0, sx] x [0, sy], walls 0.12 m thick and 2.6 m high (inner faces at
/// 0.06 from the centre lines), one point light, no doors.
inline World box_room(double sx = 3.0, double sy = 4.0)
{
  World w;
  w.name = "test_room";
  w.materials["paint"] = make_material("paint", 0.6, 0.75);
  w.materials["floor"] = make_material("floor", 0.4, 0.4);
  w.materials["wood"] = make_material("wood", 0.5, 0.5);
  w.rooms.push_back(Room{"room", "office", {0, 0}, {sx, sy}, "floor"});
  w.walls.push_back(Wall{"south", {0, 0}, {sx, 0}, 0.12, 2.6, "paint"});
  w.walls.push_back(Wall{"east", {sx, 0}, {sx, sy}, 0.12, 2.6, "paint"});
  w.walls.push_back(Wall{"north", {sx, sy}, {0, sy}, 0.12, 2.6, "paint"});
  w.walls.push_back(Wall{"west", {0, sy}, {0, 0}, 0.12, 2.6, "paint"});
  Light l;
  l.id = "lamp";
  l.kind = "point";
  l.position = {sx / 2, sy / 2, 2.3};
  l.intensity = 2.0;
  w.lights.push_back(l);
  return w;
}

/// A 4 m x 4 m box_room with one desk ("desk") centred at (2, 2): top 0.72..0.75 m over
/// x in [1.3, 2.7], y in [1.65, 2.35].
inline World room_with_desk()
{
  World w = box_room(4.0, 4.0);
  Furniture desk;
  desk.id = "desk";
  desk.type = "desk";
  desk.pose = {2.0, 2.0, 0.0};
  desk.size = {1.4, 0.7, 0.75};
  desk.material = "wood";
  w.furniture.push_back(desk);
  return w;
}

/// box_room with a doorway and a door in the west wall (x = 0) centred at y = 2, opening into the room (+x).
inline World room_with_door(bool latched)
{
  World w = box_room(4.0, 4.0);
  w.materials["door"] = make_material("door", 0.5, 0.4);
  // The west wall runs from (0,4) to (0,0): direction -y, normal (left) = +x, into the room.
  w.doorways.push_back(Doorway{"dw", "west", 2.0, 0.9, 2.05});
  Door d;
  d.id = "door";
  d.doorway = "dw";
  d.hinge = "start";
  d.swing = "positive";
  d.latched = latched;
  d.material = "door";
  w.doors.push_back(d);
  // Outside space west of the door, so the base can approach from the push side.
  w.rooms.push_back(Room{"outside", "corridor", {-3.0, 0.0}, {0.0, 4.0}, "floor"});
  w.walls.push_back(Wall{"outer_west", {-3, 4}, {-3, 0}, 0.12, 2.6, "paint"});
  w.walls.push_back(Wall{"outer_south", {-3, 0}, {0, 0}, 0.12, 2.6, "paint"});
  w.walls.push_back(Wall{"outer_north", {0, 4}, {-3, 4}, 0.12, 2.6, "paint"});
  return w;
}

inline SceneObject make_object(const std::string& id, const std::string& cls, const Eigen::Vector3d& pos,
                               double yaw = 0.0)
{
  SceneObject o;
  o.id = id;
  o.object_class = cls;
  o.pose.position = pos;
  o.pose.yaw = yaw;
  return o;
}

}  // namespace mantis_sim::test
