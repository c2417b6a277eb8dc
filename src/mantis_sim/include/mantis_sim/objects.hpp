// Procedural object meshes. Every object class is built from its `params`
// (keys below; a missing key takes the default), so a world file fully
// describes each instance; sample_object_params() draws varied parameters
// from a seed. Object frame: origin at the base centre, +z up, front (handle
// side of a mug, screen of a monitor, printed side of a poster) towards +x.
//
// Parameter keys (lengths in metres, colours r,g,b in [0,1], flags 0/1):
//  mug:            radius, height, taper (top radius = radius*(1+taper)), wall, handle,
//                  handle_radius, handle_thickness, color_{r,g,b}, band, band_{r,g,b},
//                  band_center, band_height, print (0 none, 1 dots, 2 stripes, 3 logo)
//  paper_cup:      radius_bottom, radius_top, height, lid, color_{r,g,b}, band, band_{r,g,b}
//  stapler:        length, width, height, open (0/1), open_angle, color_{r,g,b}
//  can:            radius, height, color_{r,g,b}
//  glass:          radius, height, taper
//  bottle:         radius, height, neck_radius, color_{r,g,b}, cap_{r,g,b}
//  book, box:      size_x, size_y, size_z, color_{r,g,b}
//  tape_dispenser: length, width, height, color_{r,g,b}
//  phone:          length, width, thickness, color_{r,g,b}
//  keyboard:       length, width, height, color_{r,g,b}
//  monitor:        screen_width, screen_height, stand_height, picture (0 abstract, 1 mug, 2 cup)
//  poster:         width, height, picture (1 mug, 2 cup, 3 several mugs/cups)
//  checkerboard:   cols, rows (inner corners), square, margin (white border in squares),
//                  pattern (1 printed checkerboard, 0 plain white board: then width, height
//                  give its size); a calibration target,
//                  printed side towards +x, bottom edge at the origin
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mantis_sim/world.hpp"

namespace mantis_sim
{

/// Class ids used in class masks. 0 = nothing hit. Object classes 1..14,
/// structure 20.. (pixels of structure carry instance id 0).
enum ClassId : uint8_t
{
  kClassNone = 0,
  kClassMug = 1,
  kClassPaperCup = 2,
  kClassStapler = 3,
  kClassCan = 4,
  kClassGlass = 5,
  kClassBottle = 6,
  kClassBook = 7,
  kClassBox = 8,
  kClassTapeDispenser = 9,
  kClassPhone = 10,
  kClassKeyboard = 11,
  kClassMonitor = 12,
  kClassPoster = 13,
  kClassCheckerboard = 14,
  kClassWall = 20,
  kClassFloor = 21,
  kClassCeiling = 22,
  kClassDoor = 23,
  kClassDoorHandle = 24,
  kClassFurniture = 25,
};

/// Class id of an object class name; throws std::invalid_argument for an unknown name.
uint8_t class_id(const std::string& object_class);
/// Name of a class id ("mug", "wall", ...); "none" for 0, "unknown" otherwise.
std::string class_name(uint8_t id);
/// All object class names accepted in world files.
const std::vector<std::string>& object_classes();

/// RGB texture, row-major, 8 bits per channel (sRGB-encoded), row 0 = top (v = 1).
struct Texture
{
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;
};

/// Appearance of a group of triangles: a material and optionally a texture
/// (index into Mesh::textures) that replaces the albedo.
struct Surface
{
  Material material;
  int texture = -1;
};

/// Triangle mesh. `normals` and `uvs` are per vertex and either empty or as
/// long as `vertices` (empty normals => flat shading).
struct Mesh
{
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Vector2f> uvs;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint16_t> triangle_surface;
  std::vector<Surface> surfaces;
  std::vector<Texture> textures;

  /// Axis-aligned bounds (min, max) of the vertices.
  std::pair<Eigen::Vector3f, Eigen::Vector3f> bounds() const;
};

/// Build the mesh of an object in its object frame. Throws std::invalid_argument
/// (naming the object id and key) for an unknown class or out-of-range parameter.
Mesh make_object_mesh(const SceneObject& object);

/// Draw varied parameters for `object_class` from `seed` (deterministic).
std::map<std::string, double> sample_object_params(const std::string& object_class, uint32_t seed);

/// Rotation of an object pose (Rz(yaw) * Ry(pitch) * Rx(roll)).
Eigen::Matrix3d pose_rotation(const Pose3D& pose);

}  // namespace mantis_sim
