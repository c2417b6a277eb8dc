// Internal: meshes of the world's structure (walls, floors, ceilings, furniture, doors).
#pragma once

#include "mantis_sim/objects.hpp"
#include "mantis_sim/world.hpp"

namespace mantis_sim::detail
{

/// Walls with openings for doorways (lintels above), in the map frame.
Mesh wall_mesh(const World& world);
/// Floor quads of every room (z = 0).
Mesh floor_mesh(const World& world);
/// Ceiling quads of every room at the highest wall height.
Mesh ceiling_mesh(const World& world);
/// All furniture, in the map frame.
Mesh furniture_mesh(const World& world);
/// Door leaf in the door frame: hinge axis at the origin, leaf along +x, z up.
Mesh door_leaf_mesh(const World& world, const Door& door);
/// Both lever handles (with roses and spindle) in the door frame.
Mesh door_handle_mesh(const World& world, const Door& door);
/// Boxes making up one furniture piece, in its own frame (origin = footprint centre on the floor).
/// Each entry: centre, half extents.
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> furniture_boxes(const Furniture& f);

}  // namespace mantis_sim::detail
