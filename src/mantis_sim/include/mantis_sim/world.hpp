// World model of the simulated office: floor plan, doors, furniture, objects,
// lights, materials and annotations. Plain data; see WORLD_FORMAT.md for the
// YAML form (world_yaml.hpp reads and writes it) and renderer.hpp for how it is
// turned into a ray-traced scene.
//
// Frames: the world frame is `map` (REP-105): x east, y north, z up, metres,
// angles in radians, yaw counter-clockwise about +z.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace mantis_sim
{

/// Planar pose of something standing on the floor (x, y in metres, yaw in rad).
struct Pose2D
{
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

/// Full pose: position and roll/pitch/yaw (applied as Rz(yaw) * Ry(pitch) * Rx(roll)).
struct Pose3D
{
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

/// Surface appearance. `albedo` is linear RGB in [0,1] seen by the camera;
/// `laser_reflectance` is the diffuse reflectance at the laser wavelength
/// (532 nm) in [0,1]; `specular` in [0,1] is the fraction of light reflected
/// mirror-like (a specular surface returns little laser light to the camera
/// unless the geometry is mirror-aligned); `shininess` is the Phong exponent.
struct Material
{
  std::string name;
  Eigen::Vector3d albedo{0.6, 0.6, 0.6};
  double laser_reflectance = 0.6;
  double specular = 0.0;
  double shininess = 20.0;
};

/// A room: an axis-aligned rectangle of floor with a name and a kind.
struct Room
{
  std::string id;
  std::string kind = "office";  ///< "office" or "corridor"
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
  std::string floor_material;
};

/// A wall: a straight 2-D centre-line segment extruded to `height`, `thickness` wide.
/// Its normal is the left side of start->end (direction rotated +90 deg).
struct Wall
{
  std::string id;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  double thickness = 0.12;
  double height = 2.6;
  std::string material;
};

/// An opening in a wall, `center` metres from the wall start along its centre line.
struct Doorway
{
  std::string id;
  std::string wall;
  double center = 0.0;
  double width = 0.9;
  double height = 2.05;
};

/// Lever handle on both faces of a door leaf.
struct DoorHandle
{
  double height = 1.0;        ///< height of the lever axis above the floor [m]
  double length = 0.12;       ///< lever length [m]
  double edge_offset = 0.065; ///< lever axis distance from the leaf's free edge [m]
  double standoff = 0.06;     ///< lever distance from the leaf face [m]
  double diameter = 0.02;     ///< lever bar thickness [m]
  /// Return spring of the lever [N m/rad]: a press torque tau turns it down to tau / stiffness
  /// (door_dynamics.hpp), up to kMaxLeverAngle.
  double stiffness = 2.5;
};

/// A hinged door leaf in a doorway.
///  - `hinge`: "start" or "end" — the doorway jamb (along the wall direction) holding the hinge.
///  - `swing`: "positive" or "negative" — the side of the wall normal the leaf opens into.
///    The door is pushed open from the other side (the push side).
///  - `open_angle`: leaf rotation from closed [rad], 0 = closed, up to pi/2.
struct Door
{
  std::string id;
  std::string doorway;
  std::string hinge = "start";
  std::string swing = "positive";
  double thickness = 0.04;
  DoorHandle handle;
  bool latched = true;
  bool locked = false;
  double open_angle = 0.0;
  std::string material;
  /// Leaf mass [kg]; the leaf is a uniform plate rotating about its hinge edge
  /// (moment of inertia mass * width^2 / 3). Used by DoorDynamics.
  double mass = 25.0;
  /// Viscous hinge damping [N m s/rad] (torque -damping * angular velocity).
  double hinge_damping = 6.0;
  /// Lever angle [rad] at or beyond which the latch of an unlocked door is withdrawn.
  double latch_release_angle = 0.35;
  /// Runtime state, not stored in world files: how far the lever is pressed down [rad].
  double lever_angle = 0.0;
};

/// Default lever angle [rad] at which the latch of an unlocked door is withdrawn
/// (Door::latch_release_angle holds the per-door value).
constexpr double kLatchReleaseAngle = 0.35;
/// Largest lever angle [rad] (the lever's mechanical stop).
constexpr double kMaxLeverAngle = 0.8;



/// Furniture built from boxes. `pose` is the centre of the footprint on the floor;
/// `size` is (x extent, y extent, height) in the furniture frame.
/// Types: desk (top + legs), shelf (frame + boards), chair (seat, back, legs), cabinet (solid).
struct Furniture
{
  std::string id;
  std::string type = "desk";
  Pose2D pose;
  Eigen::Vector3d size{1.4, 0.7, 0.75};
  std::string material;
  std::string room;
};

/// An object on a surface. `pose` places the object's base centre (bottom of the
/// body, on its symmetry axis). `params` holds the model parameters of the class
/// (see objects.hpp for the keys and their defaults).
struct SceneObject
{
  std::string id;
  std::string object_class;  ///< mug, paper_cup, stapler, can, glass, bottle, book, box,
                             ///< tape_dispenser, phone, keyboard, monitor, poster
  Pose3D pose;
  std::map<std::string, double> params;
  std::string support;       ///< id of the furniture or wall it rests on ("" = floor)
  unsigned seed = 0;         ///< seed for texture detail (printed patterns, pictures)
};

/// A light. kinds: "point" (position, radius for soft shadows), "area" and "window"
/// (rectangle: centre, two half-edge vectors u and v; emits towards +u x v).
struct Light
{
  std::string id;
  std::string kind = "point";
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d color{1.0, 1.0, 1.0};
  double intensity = 1.0;  ///< point: radiant intensity scale (irradiance = I / r^2); area: radiance scale
  double radius = 0.0;     ///< point light sphere radius [m] (0 = hard shadows)
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// Ambient term added everywhere (no shadows).
struct Ambient
{
  Eigen::Vector3d color{1.0, 1.0, 1.0};
  double intensity = 0.15;
};

/// Door annotation: from `approach` (a base pose on the push side, facing the door)
/// the robot can reach the handle and push.
struct DoorAnnotation
{
  std::string door;
  Pose2D approach;
  std::string push_side;  ///< "positive" or "negative" (side of the wall normal)
};

/// Desk annotation: base poses from which the scanner sees the desk top.
struct DeskAnnotation
{
  std::string desk;
  double top_height = 0.75;
  std::vector<Pose2D> scan_poses;
};

struct Annotations
{
  std::vector<DoorAnnotation> doors;
  std::vector<DeskAnnotation> desks;
};

/// The whole world. Ids are unique within their list; references use ids.
struct World
{
  std::string name;
  unsigned seed = 0;
  std::map<std::string, Material> materials;
  std::vector<Room> rooms;
  std::vector<Wall> walls;
  std::vector<Doorway> doorways;
  std::vector<Door> doors;
  std::vector<Furniture> furniture;
  std::vector<SceneObject> objects;
  Ambient ambient;
  std::vector<Light> lights;
  Annotations annotations;

  const Material& material(const std::string& material_name) const;  ///< throws std::out_of_range
  const Wall& wall(const std::string& id) const;
  const Doorway& doorway(const std::string& id) const;
  const Furniture* find_furniture(const std::string& id) const;
  int door_index(const std::string& id) const;  ///< -1 when absent
};

/// Door geometry derived from the world (all in the map frame).
struct DoorGeometry
{
  Eigen::Vector2d hinge = Eigen::Vector2d::Zero();  ///< hinge axis position on the floor
  double closed_yaw = 0.0;  ///< direction hinge -> free edge when closed
  double swing_sign = 1.0;  ///< +1: opening rotates counter-clockwise
  double width = 0.9;       ///< leaf width
  double height = 2.0;
  Eigen::Vector2d wall_normal = Eigen::Vector2d::Zero();  ///< unit wall normal (left of the wall)
  Eigen::Vector2d doorway_center = Eigen::Vector2d::Zero();
  double opening_side = 1.0;  ///< +1 leaf opens into +wall_normal side, -1 the other
  /// Yaw of the leaf (hinge -> free edge) at opening angle `angle`.
  double leaf_yaw(double angle) const { return closed_yaw + swing_sign * angle; }
};

DoorGeometry door_geometry(const World& world, const Door& door);

/// Door mechanics for the arm: press the lever of door `door_index` to `lever_angle`
/// (0 = rest .. kMaxLeverAngle). At or beyond the door's latch_release_angle the latch of an
/// unlocked door is withdrawn (`latched` becomes false and stays so: the simulated
/// doors have no closing spring, so they do not re-latch). Returns true when the
/// door is then free to swing. Throws std::out_of_range / std::invalid_argument for
/// a bad index or angle. (Renderer::set_door_lever shows the lever in images.)
bool press_door_handle(World& world, size_t door_index, double lever_angle);

/// Height of the top surface of a furniture piece (desk top, shelf top, cabinet top).
double furniture_top_height(const Furniture& f);

}  // namespace mantis_sim
