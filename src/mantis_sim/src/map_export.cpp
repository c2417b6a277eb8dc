#include "mantis_sim/map_export.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>


namespace mantis_sim
{

bool Box2D::contains(const Eigen::Vector2d& p) const
{
  const Eigen::Vector2d d = Eigen::Rotation2Dd(-yaw) * (p - center);
  return std::abs(d.x()) <= half.x() && std::abs(d.y()) <= half.y();
}

double Box2D::distance(const Eigen::Vector2d& p) const
{
  const Eigen::Vector2d d = Eigen::Rotation2Dd(-yaw) * (p - center);
  const Eigen::Vector2d q(std::max(0.0, std::abs(d.x()) - half.x()), std::max(0.0, std::abs(d.y()) - half.y()));
  return q.norm();
}

std::vector<Box2D> static_footprints(const World& world)
{
  std::vector<Box2D> out;
  for (const Wall& w : world.walls) {
    const Eigen::Vector2d dvec = w.end - w.start;
    const double len = dvec.norm();
    const Eigen::Vector2d u = dvec / len;
    const double yaw = std::atan2(u.y(), u.x());
    std::vector<std::pair<double, double>> open;
    for (const Doorway& dw : world.doorways) {
      if (dw.wall == w.id) {
        open.emplace_back(dw.center - dw.width / 2, dw.center + dw.width / 2);
      }
    }
    std::sort(open.begin(), open.end());
    double pos = -w.thickness / 2;
    auto piece = [&](double a, double b) {
      if (b - a > 1e-6) {
        out.push_back(Box2D{w.start + u * ((a + b) / 2), {(b - a) / 2, w.thickness / 2}, yaw, w.id, "wall"});
      }
    };
    for (const auto& [a, b] : open) {
      piece(pos, a);
      pos = b;
    }
    piece(pos, len + w.thickness / 2);
  }
  for (const Furniture& f : world.furniture) {
    out.push_back(Box2D{{f.pose.x, f.pose.y}, {f.size.x() / 2, f.size.y() / 2}, f.pose.yaw, f.id, "furniture"});
  }
  return out;
}

Box2D door_leaf_footprint(const World& world, size_t i, double angle)
{
  const Door& door = world.doors.at(i);
  const DoorGeometry g = door_geometry(world, door);
  const double yaw = g.leaf_yaw(angle);
  const Eigen::Vector2d dir(std::cos(yaw), std::sin(yaw));
  return Box2D{g.hinge + dir * (g.width / 2), {g.width / 2, door.thickness / 2}, yaw, door.id, "door"};
}

void MapExportParams::validate() const
{
  if (!(resolution >= 0.005 && resolution <= 1.0)) {
    throw std::invalid_argument("MapExportParams.resolution: expected [0.005, 1] m, got " + std::to_string(resolution));
  }
  if (!(margin >= 0 && margin <= 10)) {
    throw std::invalid_argument("MapExportParams.margin: expected [0, 10] m");
  }
}

uint8_t OccupancyGrid::at(const Eigen::Vector2d& p) const
{
  const int cx = static_cast<int>(std::floor((p.x() - origin.x()) / resolution));
  const int cy = static_cast<int>(std::floor((p.y() - origin.y()) / resolution));
  if (cx < 0 || cy < 0 || cx >= width || cy >= height) {
    return kUnknown;
  }
  return cells[static_cast<size_t>(height - 1 - cy) * width + cx];
}

OccupancyGrid make_occupancy_grid(const World& world, const MapExportParams& params)
{
  params.validate();
  if (world.walls.empty() && world.rooms.empty()) {
    throw std::invalid_argument("make_occupancy_grid: world '" + world.name + "' has no walls or rooms");
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e18);
  Eigen::Vector2d hi = -lo;
  for (const Wall& w : world.walls) {
    lo = lo.cwiseMin(w.start).cwiseMin(w.end);
    hi = hi.cwiseMax(w.start).cwiseMax(w.end);
  }
  for (const Room& r : world.rooms) {
    lo = lo.cwiseMin(r.min);
    hi = hi.cwiseMax(r.max);
  }
  const double res = params.resolution;
  OccupancyGrid g;
  g.resolution = res;
  g.origin = Eigen::Vector2d(std::floor((lo.x() - params.margin) / res) * res,
                             std::floor((lo.y() - params.margin) / res) * res);
  g.width = static_cast<int>(std::ceil((hi.x() + params.margin - g.origin.x()) / res));
  g.height = static_cast<int>(std::ceil((hi.y() + params.margin - g.origin.y()) / res));
  g.cells.assign(static_cast<size_t>(g.width) * g.height, OccupancyGrid::kUnknown);
  std::vector<Box2D> obstacles = static_footprints(world);
  if (params.doors_as_obstacles) {
    for (size_t i = 0; i < world.doors.size(); ++i) {
      obstacles.push_back(door_leaf_footprint(world, i, world.doors[i].open_angle));
    }
  }
  std::vector<Box2D> openings;
  for (const Doorway& dw : world.doorways) {
    const Wall& w = world.wall(dw.wall);
    const Eigen::Vector2d u = (w.end - w.start).normalized();
    openings.push_back(Box2D{w.start + u * dw.center, {dw.width / 2, w.thickness / 2 + 0.01}, std::atan2(u.y(), u.x()),
                             dw.id, "doorway"});
  }
  // A cell is occupied when any obstacle overlaps it (tested at the centre with a half-cell margin).
  const double half_cell = res * 0.5;
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      const Eigen::Vector2d p(g.origin.x() + (col + 0.5) * res, g.origin.y() + (g.height - 1 - row + 0.5) * res);
      uint8_t v = OccupancyGrid::kUnknown;
      for (const Room& r : world.rooms) {
        if (p.x() >= r.min.x() && p.x() <= r.max.x() && p.y() >= r.min.y() && p.y() <= r.max.y()) {
          v = OccupancyGrid::kFree;
          break;
        }
      }
      if (v == OccupancyGrid::kUnknown &&
          std::any_of(openings.begin(), openings.end(), [&](const Box2D& b) { return b.contains(p); })) {
        v = OccupancyGrid::kFree;
      }
      for (const Box2D& b : obstacles) {
        if (b.distance(p) <= half_cell) {
          v = OccupancyGrid::kOccupied;
          break;
        }
      }
      g.cells[static_cast<size_t>(row) * g.width + col] = v;
    }
  }
  return g;
}

namespace
{

std::string num(double v)
{
  if (v == 0.0) {
    return "0";
  }
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

void write_text(const std::string& path, const std::string& text)
{
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) {
    throw std::runtime_error("cannot write '" + path + "'");
  }
}

}  // namespace

void write_map(const OccupancyGrid& g, const std::string& dir, const std::string& name)
{
  const std::filesystem::path base(dir);
  const std::string pgm = (base / (name + ".pgm")).string();
  {
    std::ofstream out(pgm, std::ios::binary);
    out << "P5\n# mantis_sim occupancy grid\n" << g.width << " " << g.height << "\n255\n";
    out.write(reinterpret_cast<const char*>(g.cells.data()), static_cast<std::streamsize>(g.cells.size()));
    if (!out) {
      throw std::runtime_error("cannot write map image '" + pgm + "'");
    }
  }
  std::string y;
  y += "image: " + name + ".pgm\n";
  y += "mode: trinary\n";
  y += "resolution: " + num(g.resolution) + "\n";
  y += "origin: [" + num(g.origin.x()) + ", " + num(g.origin.y()) + ", 0.0]\n";
  y += "negate: 0\n";
  y += "occupied_thresh: 0.65\n";
  y += "free_thresh: 0.196\n";
  write_text((base / (name + ".yaml")).string(), y);
}

std::string annotations_to_yaml(const World& w)
{
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "world" << YAML::Value << w.name;
  e << YAML::Key << "frame_id" << YAML::Value << "map";
  e << YAML::Key << "doors" << YAML::Value << YAML::BeginSeq;
  for (const DoorAnnotation& a : w.annotations.doors) {
    const int di = w.door_index(a.door);
    const Door& d = w.doors[di];
    const DoorGeometry g = door_geometry(w, d);
    e << YAML::BeginMap;
    e << YAML::Key << "id" << YAML::Value << a.door;
    e << YAML::Key << "approach" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value
      << num(a.approach.x) << YAML::Key << "y" << YAML::Value << num(a.approach.y) << YAML::Key << "yaw"
      << YAML::Value << num(a.approach.yaw) << YAML::EndMap;
    e << YAML::Key << "push_side" << YAML::Value << a.push_side;
    e << YAML::Key << "center" << YAML::Value << YAML::Flow << YAML::BeginSeq << num(g.doorway_center.x())
      << num(g.doorway_center.y()) << YAML::EndSeq;
    e << YAML::Key << "hinge" << YAML::Value << YAML::Flow << YAML::BeginSeq << num(g.hinge.x()) << num(g.hinge.y())
      << YAML::EndSeq;
    e << YAML::Key << "width" << YAML::Value << num(g.width);
    e << YAML::Key << "handle_height" << YAML::Value << num(d.handle.height);
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "desks" << YAML::Value << YAML::BeginSeq;
  for (const DeskAnnotation& a : w.annotations.desks) {
    const Furniture* f = w.find_furniture(a.desk);
    e << YAML::BeginMap;
    e << YAML::Key << "id" << YAML::Value << a.desk;
    if (f && !f->room.empty()) {
      e << YAML::Key << "room" << YAML::Value << f->room;
    }
    e << YAML::Key << "top_height" << YAML::Value << num(a.top_height);
    if (f) {
      e << YAML::Key << "pose" << YAML::Value << YAML::Flow << YAML::BeginSeq << num(f->pose.x) << num(f->pose.y)
        << num(f->pose.yaw) << YAML::EndSeq;
      e << YAML::Key << "size" << YAML::Value << YAML::Flow << YAML::BeginSeq << num(f->size.x()) << num(f->size.y())
        << num(f->size.z()) << YAML::EndSeq;
    }
    e << YAML::Key << "scan_poses" << YAML::Value << YAML::BeginSeq;
    for (const Pose2D& p : a.scan_poses) {
      e << YAML::Flow << YAML::BeginMap << YAML::Key << "x" << YAML::Value << num(p.x) << YAML::Key << "y"
        << YAML::Value << num(p.y) << YAML::Key << "yaw" << YAML::Value << num(p.yaw) << YAML::EndMap;
    }
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

void write_annotations(const World& world, const std::string& path)
{
  write_text(path, annotations_to_yaml(world));
}

}  // namespace mantis_sim
