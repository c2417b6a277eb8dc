#include "scene_meshes.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "mesh_builder.hpp"

namespace mantis_sim::detail
{

Mesh wall_mesh(const World& world)
{
  Mesh m;
  MeshBuilder b(m);
  std::map<std::string, uint16_t> surfaces;
  for (const Wall& w : world.walls) {
    if (!surfaces.count(w.material)) {
      surfaces[w.material] = b.add_surface(world.material(w.material));
    }
    const uint16_t s = surfaces[w.material];
    const Eigen::Vector2d d = w.end - w.start;
    const double len = d.norm();
    const Eigen::Vector2d u = d / len;
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    R.col(0) = Eigen::Vector3d(u.x(), u.y(), 0);
    R.col(1) = Eigen::Vector3d(-u.y(), u.x(), 0);
    // Openings along the wall, sorted.
    std::vector<std::pair<double, const Doorway*>> open;
    for (const Doorway& dw : world.doorways) {
      if (dw.wall == w.id) {
        open.emplace_back(dw.center - dw.width / 2, &dw);
      }
    }
    std::sort(open.begin(), open.end(), [](const auto& a, const auto& c) { return a.first < c.first; });
    auto segment = [&](double a, double c, double z0, double z1) {
      if (c - a < 1e-6 || z1 - z0 < 1e-6) {
        return;
      }
      const Eigen::Vector2d mid = w.start + u * ((a + c) / 2);
      b.add_box({mid.x(), mid.y(), (z0 + z1) / 2}, {(c - a) / 2, w.thickness / 2, (z1 - z0) / 2}, R, s);
    };
    // Walls are extended by half their thickness at both ends so corners close.
    double pos = -w.thickness / 2;
    for (const auto& [a, dw] : open) {
      segment(pos, a, 0.0, w.height);
      segment(a, a + dw->width, dw->height, w.height);
      pos = a + dw->width;
    }
    segment(pos, len + w.thickness / 2, 0.0, w.height);
  }
  return m;
}

Mesh floor_mesh(const World& world)
{
  Mesh m;
  MeshBuilder b(m);
  for (const Room& r : world.rooms) {
    const uint16_t s = b.add_surface(world.material(r.floor_material));
    const Eigen::Vector2d c = (r.min + r.max) / 2;
    const Eigen::Vector2d h = (r.max - r.min) / 2;
    b.add_quad({c.x(), c.y(), 0.0}, {h.x(), 0, 0}, {0, h.y(), 0}, s);
  }
  // Floor under the doorways (between rooms).
  for (const Doorway& dw : world.doorways) {
    const Wall& w = world.wall(dw.wall);
    const Eigen::Vector2d u = (w.end - w.start).normalized();
    const Eigen::Vector2d n(-u.y(), u.x());
    const Eigen::Vector2d c = w.start + u * dw.center;
    const std::string mat = world.rooms.empty() ? w.material : world.rooms.front().floor_material;
    const uint16_t s = b.add_surface(world.material(mat));
    b.add_quad({c.x(), c.y(), 0.0}, Eigen::Vector3d(u.x(), u.y(), 0) * dw.width / 2,
               Eigen::Vector3d(n.x(), n.y(), 0) * (w.thickness / 2 + 0.01), s);
  }
  return m;
}

Mesh ceiling_mesh(const World& world)
{
  Mesh m;
  MeshBuilder b(m);
  double h = 0.0;
  for (const Wall& w : world.walls) {
    h = std::max(h, w.height);
  }
  if (h <= 0.0) {
    return m;
  }
  Material ceiling;
  ceiling.name = "ceiling";
  ceiling.albedo = {0.85, 0.85, 0.85};
  ceiling.laser_reflectance = 0.8;
  const uint16_t s = b.add_surface(ceiling);
  for (const Room& r : world.rooms) {
    const Eigen::Vector2d c = (r.min + r.max) / 2;
    const Eigen::Vector2d hh = (r.max - r.min) / 2;
    b.add_quad({c.x(), c.y(), h}, {0, hh.y(), 0}, {hh.x(), 0, 0}, s);
  }
  return m;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> furniture_boxes(const Furniture& f)
{
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  const double sx = f.size.x() / 2;
  const double sy = f.size.y() / 2;
  const double h = f.size.z();
  auto box = [&](double x0, double y0, double z0, double x1, double y1, double z1) {
    out.emplace_back(Eigen::Vector3d((x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2),
                     Eigen::Vector3d((x1 - x0) / 2, (y1 - y0) / 2, (z1 - z0) / 2));
  };
  if (f.type == "desk") {
    const double top = 0.03;
    const double leg = 0.05;
    box(-sx, -sy, h - top, sx, sy, h);
    for (int i = 0; i < 4; ++i) {
      const double x = (i & 1) ? sx - 0.03 - leg : -sx + 0.03;
      const double y = (i & 2) ? sy - 0.03 - leg : -sy + 0.03;
      box(x, y, 0, x + leg, y + leg, h - top);
    }
    // Modesty panel at the back (-x side) between the legs.
    box(-sx + 0.03, -sy + 0.08, h * 0.35, -sx + 0.05, sy - 0.08, h - top);
  } else if (f.type == "shelf") {
    const double t = 0.02;
    box(-sx, -sy, 0, sx, -sy + t, h);
    box(-sx, sy - t, 0, sx, sy, h);
    box(-sx, -sy + t, 0, -sx + t, sy - t, h);
    const int boards = std::max(2, static_cast<int>(h / 0.35) + 1);
    for (int i = 0; i < boards; ++i) {
      const double z = (h - t) * i / (boards - 1);
      box(-sx + t, -sy + t, z, sx, sy - t, z + t);
    }
  } else if (f.type == "chair") {
    const double seat = std::min(0.46, h);
    const double leg = 0.03;
    box(-sx, -sy, seat - 0.04, sx, sy, seat);
    for (int i = 0; i < 4; ++i) {
      const double x = (i & 1) ? sx - leg : -sx;
      const double y = (i & 2) ? sy - leg : -sy;
      box(x, y, 0, x + leg, y + leg, seat - 0.04);
    }
    if (h > seat + 0.05) {
      box(-sx, -sy, seat, -sx + 0.03, sy, h);
    }
  } else {
    box(-sx, -sy, 0, sx, sy, h);
  }
  return out;
}

Mesh furniture_mesh(const World& world)
{
  Mesh m;
  MeshBuilder b(m);
  std::map<std::string, uint16_t> surfaces;
  for (const Furniture& f : world.furniture) {
    if (!surfaces.count(f.material)) {
      surfaces[f.material] = b.add_surface(world.material(f.material));
    }
    const Eigen::Matrix3d R = Eigen::AngleAxisd(f.pose.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d t(f.pose.x, f.pose.y, 0.0);
    for (const auto& [c, h] : furniture_boxes(f)) {
      b.add_box(R * c + t, h, R, surfaces[f.material]);
    }
  }
  return m;
}

Mesh door_leaf_mesh(const World& world, const Door& door)
{
  Mesh m;
  MeshBuilder b(m);
  const DoorGeometry g = door_geometry(world, door);
  const uint16_t s = b.add_surface(world.material(door.material));
  b.add_aabb({0.0, -door.thickness / 2, 0.005}, {g.width, door.thickness / 2, g.height}, s);
  return m;
}

Mesh door_handle_mesh(const World& world, const Door& door)
{
  Mesh m;
  MeshBuilder b(m);
  const DoorGeometry g = door_geometry(world, door);
  Material metal;
  metal.name = "handle_metal";
  metal.albedo = {0.72, 0.72, 0.74};
  metal.laser_reflectance = 0.35;
  metal.specular = 0.5;
  metal.shininess = 80;
  const uint16_t s = b.add_surface(metal);
  const DoorHandle& h = door.handle;
  const double xa = g.width - h.edge_offset;  // lever axis
  for (int side = -1; side <= 1; side += 2) {
    const double y_face = side * door.thickness / 2;
    const double y_lever = side * (door.thickness / 2 + h.standoff);
    // Rose plate on the leaf face.
    b.add_box({xa, y_face + side * 0.004, h.height}, {0.028, 0.004, 0.028}, Eigen::Matrix3d::Identity(), s);
    // Spindle from the face to the lever.
    b.add_tube({{xa, y_face, h.height}, {xa, y_lever, h.height}}, h.diameter / 2 + 0.002, 12, s);
    // Lever bar pointing towards the hinge, turned down about the spindle by the lever angle.
    const double c = std::cos(door.lever_angle);
    const double sn = std::sin(door.lever_angle);
    auto lever_point = [&](double dx) { return Eigen::Vector3d(xa + dx * c, y_lever, h.height + dx * sn); };
    b.add_tube({lever_point(h.diameter / 2), lever_point(-h.length)}, h.diameter / 2, 12, s);
  }
  return m;
}

}  // namespace mantis_sim::detail
