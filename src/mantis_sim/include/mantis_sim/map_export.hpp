// 2-D footprints of the world and the occupancy grid in ROS map_server format.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "mantis_sim/world.hpp"

namespace mantis_sim
{

/// Oriented rectangle on the floor (map frame).
struct Box2D
{
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  Eigen::Vector2d half = Eigen::Vector2d::Zero();
  double yaw = 0.0;
  std::string id;    ///< wall, furniture or door id
  std::string kind;  ///< "wall", "furniture" or "door"
  bool contains(const Eigen::Vector2d& p) const;
  /// Distance from `p` to the rectangle (0 inside).
  double distance(const Eigen::Vector2d& p) const;
};

/// Wall pieces (doorways cut out; extended by half the thickness at each end as in the renderer)
/// and furniture footprints.
std::vector<Box2D> static_footprints(const World& world);
/// The leaf of door `door_index` at opening angle `angle`.
Box2D door_leaf_footprint(const World& world, size_t door_index, double angle);

struct MapExportParams
{
  double resolution = 0.05;  ///< cell size [m]
  double margin = 0.5;       ///< unknown border around the walls [m]
  bool doors_as_obstacles = true;  ///< draw door leaves at their current angle
  void validate() const;
};

/// ROS map_server convention: row 0 is the top of the image (largest y);
/// cells are 0 (occupied), 254 (free) or 205 (unknown).
struct OccupancyGrid
{
  int width = 0;
  int height = 0;
  double resolution = 0.05;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< map-frame position of the lower-left corner of cell (0, height-1)
  std::vector<uint8_t> cells;
  static constexpr uint8_t kOccupied = 0;
  static constexpr uint8_t kFree = 254;
  static constexpr uint8_t kUnknown = 205;
  uint8_t at(const Eigen::Vector2d& p_map) const;  ///< kUnknown outside the grid
};

/// Rasterise the world: inside walls, furniture and (closed) door leaves => occupied;
/// inside rooms and doorways => free; elsewhere unknown.
OccupancyGrid make_occupancy_grid(const World& world, const MapExportParams& params = {});

/// Write `dir/name.pgm` (binary P5) and `dir/name.yaml` (image, resolution, origin,
/// negate, occupied_thresh, free_thresh). Throws std::runtime_error on I/O failure.
void write_map(const OccupancyGrid& grid, const std::string& dir, const std::string& name = "map");

/// Annotations YAML: doors (approach poses, push side, hinge, handle height) and desks (scan poses).
std::string annotations_to_yaml(const World& world);
void write_annotations(const World& world, const std::string& path);

}  // namespace mantis_sim
