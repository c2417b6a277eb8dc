#include "mantis_sim/world_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace mantis_sim
{
namespace
{

constexpr int kFormatVersion = 1;

/// Reads typed values from YAML nodes, naming file, key path and line on error.
class Reader
{
public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& what) const
  {
    std::ostringstream msg;
    msg << source_;
    if (node.IsDefined() && node.Mark().line >= 0) {
      msg << ":" << node.Mark().line + 1;
    }
    msg << ": key '" << key << "': " << what;
    throw WorldFormatError(msg.str());
  }

  static std::string describe(const YAML::Node& node)
  {
    if (!node.IsDefined()) {
      return "nothing (missing)";
    }
    if (node.IsScalar()) {
      return "'" + node.Scalar() + "'";
    }
    if (node.IsSequence()) {
      return "a list";
    }
    if (node.IsMap()) {
      return "a map";
    }
    return "null";
  }

  double number(const YAML::Node& node, const std::string& key, double lo, double hi) const
  {
    if (!node.IsDefined() || !node.IsScalar()) {
      fail(node, key, "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + describe(node));
    }
    const std::string& s = node.Scalar();
    double v = 0.0;
    const auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    if (res.ec != std::errc() || res.ptr != s.data() + s.size() || !std::isfinite(v)) {
      fail(node, key, "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + describe(node));
    }
    if (v < lo || v > hi) {
      fail(node, key, "expected a number in [" + fmt(lo) + ", " + fmt(hi) + "], got " + s);
    }
    return v;
  }

  double number_or(const YAML::Node& map, const std::string& name, const std::string& path, double lo,
                   double hi, double dflt) const
  {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) {
      return dflt;
    }
    return number(n, path + "." + name, lo, hi);
  }

  double req_number(const YAML::Node& map, const std::string& name, const std::string& path, double lo,
                    double hi) const
  {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) {
      fail(map, path + "." + name, "required number in [" + fmt(lo) + ", " + fmt(hi) + "] is missing");
    }
    return number(n, path + "." + name, lo, hi);
  }

  std::string string(const YAML::Node& node, const std::string& key) const
  {
    if (!node.IsDefined() || !node.IsScalar() || node.Scalar().empty()) {
      fail(node, key, "expected a non-empty string, got " + describe(node));
    }
    return node.Scalar();
  }

  std::string req_string(const YAML::Node& map, const std::string& name, const std::string& path) const
  {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) {
      fail(map, path + "." + name, "required string is missing");
    }
    return string(n, path + "." + name);
  }

  std::string string_or(const YAML::Node& map, const std::string& name, const std::string& path,
                        const std::string& dflt) const
  {
    const YAML::Node n = map[name];
    return n.IsDefined() ? string(n, path + "." + name) : dflt;
  }

  std::string choice(const YAML::Node& map, const std::string& name, const std::string& path,
                     const std::vector<std::string>& allowed, const std::string& dflt) const
  {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) {
      return dflt;
    }
    const std::string v = string(n, path + "." + name);
    for (const auto& a : allowed) {
      if (a == v) {
        return v;
      }
    }
    std::string list;
    for (const auto& a : allowed) {
      list += (list.empty() ? "" : ", ") + a;
    }
    fail(n, path + "." + name, "expected one of {" + list + "}, got '" + v + "'");
  }

  bool boolean_or(const YAML::Node& map, const std::string& name, const std::string& path, bool dflt) const
  {
    const YAML::Node n = map[name];
    if (!n.IsDefined()) {
      return dflt;
    }
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True") {
        return true;
      }
      if (s == "false" || s == "False") {
        return false;
      }
    }
    fail(n, path + "." + name, "expected true or false, got " + describe(n));
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& key, size_t count, double lo,
                              double hi) const
  {
    if (!node.IsDefined() || !node.IsSequence() || node.size() != count) {
      fail(node, key,
           "expected a list of " + std::to_string(count) + " numbers in [" + fmt(lo) + ", " + fmt(hi) + "], got " +
             describe(node) + (node.IsSequence() ? " of " + std::to_string(node.size()) : ""));
    }
    std::vector<double> out;
    for (size_t i = 0; i < count; ++i) {
      out.push_back(number(node[i], key + "[" + std::to_string(i) + "]", lo, hi));
    }
    return out;
  }

  Eigen::Vector2d vec2(const YAML::Node& map, const std::string& name, const std::string& path) const
  {
    const auto v = numbers(map[name], path + "." + name, 2, -1e4, 1e4);
    return {v[0], v[1]};
  }

  Eigen::Vector3d vec3(const YAML::Node& map, const std::string& name, const std::string& path, double lo,
                       double hi) const
  {
    const auto v = numbers(map[name], path + "." + name, 3, lo, hi);
    return {v[0], v[1], v[2]};
  }

  Eigen::Vector3d vec3_or(const YAML::Node& map, const std::string& name, const std::string& path, double lo,
                          double hi, const Eigen::Vector3d& dflt) const
  {
    return map[name].IsDefined() ? vec3(map, name, path, lo, hi) : dflt;
  }

  Pose2D pose2d(const YAML::Node& node, const std::string& key) const
  {
    const auto v = numbers(node, key, 3, -1e4, 1e4);
    return {v[0], v[1], v[2]};
  }

  void require_map(const YAML::Node& node, const std::string& key) const
  {
    if (!node.IsDefined() || !node.IsMap()) {
      fail(node, key, "expected a map, got " + describe(node));
    }
  }

  /// Rejects keys not in `allowed` so typos do not pass silently.
  void known_keys(const YAML::Node& map, const std::string& path, const std::set<std::string>& allowed) const
  {
    for (const auto& kv : map) {
      const std::string k = kv.first.Scalar();
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) {
          list += (list.empty() ? "" : ", ") + a;
        }
        fail(kv.first, path + "." + k, "unknown key (expected one of: " + list + ")");
      }
    }
  }

  const YAML::Node seq(const YAML::Node& root, const std::string& name) const
  {
    const YAML::Node n = root[name];
    if (n.IsDefined() && !n.IsSequence() && !n.IsNull()) {
      fail(n, name, "expected a list, got " + describe(n));
    }
    return n;
  }

  static std::string fmt(double v)
  {
    std::ostringstream s;
    s << v;
    return s.str();
  }

private:
  std::string source_;
};

std::string index_key(const std::string& list, size_t i)
{
  return list + "[" + std::to_string(i) + "]";
}

Material read_material(const Reader& r, const std::string& name, const YAML::Node& n)
{
  const std::string path = "materials." + name;
  r.require_map(n, path);
  r.known_keys(n, path, {"albedo", "laser_reflectance", "specular", "shininess"});
  Material m;
  m.name = name;
  m.albedo = r.vec3(n, "albedo", path, 0.0, 1.0);
  m.laser_reflectance = r.req_number(n, "laser_reflectance", path, 0.0, 1.0);
  m.specular = r.number_or(n, "specular", path, 0.0, 1.0, 0.0);
  m.shininess = r.number_or(n, "shininess", path, 1.0, 10000.0, 20.0);
  return m;
}

}  // namespace

World parse_world(const std::string& yaml_text, const std::string& source_name)
{
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw WorldFormatError(source_name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  const Reader r(source_name);
  if (!root.IsMap()) {
    r.fail(root, "<root>", "expected a map with key 'mantis_world', got " + Reader::describe(root));
  }
  r.known_keys(root, "<root>",
               {"mantis_world", "name", "seed", "materials", "rooms", "walls", "doorways", "doors", "furniture",
                "objects", "ambient", "lights", "annotations"});
  const double version = r.req_number(root, "mantis_world", "<root>", 1, 1000);
  if (static_cast<int>(version) != kFormatVersion) {
    r.fail(root["mantis_world"], "mantis_world", "unsupported format version (expected 1)");
  }
  World w;
  w.name = r.string_or(root, "name", "<root>", "world");
  w.seed = static_cast<unsigned>(r.number_or(root, "seed", "<root>", 0, 4294967295.0, 0));

  const YAML::Node mats = root["materials"];
  if (mats.IsDefined()) {
    r.require_map(mats, "materials");
    for (const auto& kv : mats) {
      const std::string name = kv.first.Scalar();
      w.materials[name] = read_material(r, name, kv.second);
    }
  }

  const YAML::Node rooms = r.seq(root, "rooms");
  for (size_t i = 0; rooms.IsDefined() && i < rooms.size(); ++i) {
    const std::string p = index_key("rooms", i);
    const YAML::Node n = rooms[i];
    r.require_map(n, p);
    r.known_keys(n, p, {"id", "kind", "min", "max", "floor_material"});
    Room room;
    room.id = r.req_string(n, "id", p);
    room.kind = r.choice(n, "kind", p, {"office", "corridor"}, "office");
    room.min = r.vec2(n, "min", p);
    room.max = r.vec2(n, "max", p);
    room.floor_material = r.req_string(n, "floor_material", p);
    if (!(room.max.x() > room.min.x() && room.max.y() > room.min.y())) {
      r.fail(n["max"], p + ".max", "expected max > min in x and y");
    }
    w.rooms.push_back(room);
  }

  const YAML::Node walls = r.seq(root, "walls");
  for (size_t i = 0; walls.IsDefined() && i < walls.size(); ++i) {
    const std::string p = index_key("walls", i);
    const YAML::Node n = walls[i];
    r.require_map(n, p);
    r.known_keys(n, p, {"id", "start", "end", "thickness", "height", "material"});
    Wall wall;
    wall.id = r.req_string(n, "id", p);
    wall.start = r.vec2(n, "start", p);
    wall.end = r.vec2(n, "end", p);
    wall.thickness = r.number_or(n, "thickness", p, 0.01, 1.0, 0.12);
    wall.height = r.number_or(n, "height", p, 0.1, 10.0, 2.6);
    wall.material = r.req_string(n, "material", p);
    if ((wall.end - wall.start).norm() < 0.05) {
      r.fail(n["end"], p + ".end", "wall shorter than 5 cm");
    }
    w.walls.push_back(wall);
  }

  const YAML::Node doorways = r.seq(root, "doorways");
  for (size_t i = 0; doorways.IsDefined() && i < doorways.size(); ++i) {
    const std::string p = index_key("doorways", i);
    const YAML::Node n = doorways[i];
    r.require_map(n, p);
    r.known_keys(n, p, {"id", "wall", "center", "width", "height"});
    Doorway d;
    d.id = r.req_string(n, "id", p);
    d.wall = r.req_string(n, "wall", p);
    d.center = r.req_number(n, "center", p, 0.0, 1e4);
    d.width = r.number_or(n, "width", p, 0.5, 3.0, 0.9);
    d.height = r.number_or(n, "height", p, 1.5, 4.0, 2.05);
    w.doorways.push_back(d);
  }

  const YAML::Node doors = r.seq(root, "doors");
  for (size_t i = 0; doors.IsDefined() && i < doors.size(); ++i) {
    const std::string p = index_key("doors", i);
    const YAML::Node n = doors[i];
    r.require_map(n, p);
    r.known_keys(n, p,
                 {"id", "doorway", "hinge", "swing", "thickness", "handle", "latched", "locked", "open_angle",
                  "material", "mass", "hinge_damping", "latch_release_angle"});
    Door d;
    d.id = r.req_string(n, "id", p);
    d.doorway = r.req_string(n, "doorway", p);
    d.hinge = r.choice(n, "hinge", p, {"start", "end"}, "start");
    d.swing = r.choice(n, "swing", p, {"positive", "negative"}, "positive");
    d.thickness = r.number_or(n, "thickness", p, 0.01, 0.2, 0.04);
    d.latched = r.boolean_or(n, "latched", p, true);
    d.locked = r.boolean_or(n, "locked", p, false);
    d.open_angle = r.number_or(n, "open_angle", p, 0.0, M_PI / 2.0 + 1e-9, 0.0);
    d.material = r.req_string(n, "material", p);
    d.mass = r.number_or(n, "mass", p, 1.0, 500.0, d.mass);
    d.hinge_damping = r.number_or(n, "hinge_damping", p, 0.0, 1000.0, d.hinge_damping);
    d.latch_release_angle = r.number_or(n, "latch_release_angle", p, 0.05, kMaxLeverAngle, d.latch_release_angle);
    const YAML::Node h = n["handle"];
    if (h.IsDefined()) {
      const std::string hp = p + ".handle";
      r.require_map(h, hp);
      r.known_keys(h, hp, {"height", "length", "edge_offset", "standoff", "diameter", "stiffness"});
      d.handle.height = r.number_or(h, "height", hp, 0.5, 1.5, d.handle.height);
      d.handle.length = r.number_or(h, "length", hp, 0.05, 0.3, d.handle.length);
      d.handle.edge_offset = r.number_or(h, "edge_offset", hp, 0.02, 0.3, d.handle.edge_offset);
      d.handle.standoff = r.number_or(h, "standoff", hp, 0.02, 0.15, d.handle.standoff);
      d.handle.diameter = r.number_or(h, "diameter", hp, 0.005, 0.05, d.handle.diameter);
      d.handle.stiffness = r.number_or(h, "stiffness", hp, 0.1, 100.0, d.handle.stiffness);
    }
    w.doors.push_back(d);
  }

  const YAML::Node furniture = r.seq(root, "furniture");
  for (size_t i = 0; furniture.IsDefined() && i < furniture.size(); ++i) {
    const std::string p = index_key("furniture", i);
    const YAML::Node n = furniture[i];
    r.require_map(n, p);
    r.known_keys(n, p, {"id", "type", "pose", "size", "material", "room"});
    Furniture f;
    f.id = r.req_string(n, "id", p);
    f.type = r.choice(n, "type", p, {"desk", "shelf", "chair", "cabinet"}, "desk");
    f.pose = r.pose2d(n["pose"], p + ".pose");
    f.size = r.vec3(n, "size", p, 0.05, 5.0);
    f.material = r.req_string(n, "material", p);
    f.room = r.string_or(n, "room", p, "");
    w.furniture.push_back(f);
  }

  const YAML::Node objects = r.seq(root, "objects");
  for (size_t i = 0; objects.IsDefined() && i < objects.size(); ++i) {
    const std::string p = index_key("objects", i);
    const YAML::Node n = objects[i];
    r.require_map(n, p);
    r.known_keys(n, p, {"id", "class", "pose", "params", "support", "seed"});
    SceneObject o;
    o.id = r.req_string(n, "id", p);
    o.object_class = r.choice(n, "class", p,
                              {"mug", "paper_cup", "stapler", "can", "glass", "bottle", "book", "box",
                               "tape_dispenser", "phone", "keyboard", "monitor", "poster"},
                              "");
    if (o.object_class.empty()) {
      r.fail(n, p + ".class", "required string is missing");
    }
    const YAML::Node pose = n["pose"];
    r.require_map(pose, p + ".pose");
    r.known_keys(pose, p + ".pose", {"xyz", "rpy"});
    o.pose.position = r.vec3(pose, "xyz", p + ".pose", -1e4, 1e4);
    const Eigen::Vector3d rpy = r.vec3_or(pose, "rpy", p + ".pose", -10.0, 10.0, Eigen::Vector3d::Zero());
    o.pose.roll = rpy.x();
    o.pose.pitch = rpy.y();
    o.pose.yaw = rpy.z();
    const YAML::Node params = n["params"];
    if (params.IsDefined()) {
      r.require_map(params, p + ".params");
      for (const auto& kv : params) {
        const std::string k = kv.first.Scalar();
        o.params[k] = r.number(kv.second, p + ".params." + k, -1e4, 1e4);
      }
    }
    o.support = r.string_or(n, "support", p, "");
    o.seed = static_cast<unsigned>(r.number_or(n, "seed", p, 0, 4294967295.0, 0));
    w.objects.push_back(o);
  }

  const YAML::Node amb = root["ambient"];
  if (amb.IsDefined()) {
    r.require_map(amb, "ambient");
    r.known_keys(amb, "ambient", {"color", "intensity"});
    w.ambient.color = r.vec3_or(amb, "color", "ambient", 0.0, 1.0, w.ambient.color);
    w.ambient.intensity = r.number_or(amb, "intensity", "ambient", 0.0, 10.0, w.ambient.intensity);
  }

  const YAML::Node lights = r.seq(root, "lights");
  for (size_t i = 0; lights.IsDefined() && i < lights.size(); ++i) {
    const std::string p = index_key("lights", i);
    const YAML::Node n = lights[i];
    r.require_map(n, p);
    r.known_keys(n, p, {"id", "kind", "position", "color", "intensity", "radius", "u", "v"});
    Light l;
    l.id = r.req_string(n, "id", p);
    l.kind = r.choice(n, "kind", p, {"point", "area", "window"}, "point");
    l.position = r.vec3(n, "position", p, -1e4, 1e4);
    l.color = r.vec3_or(n, "color", p, 0.0, 1.0, l.color);
    l.intensity = r.req_number(n, "intensity", p, 0.0, 1e4);
    l.radius = r.number_or(n, "radius", p, 0.0, 2.0, 0.0);
    if (l.kind != "point") {
      l.u = r.vec3(n, "u", p, -100.0, 100.0);
      l.v = r.vec3(n, "v", p, -100.0, 100.0);
      if (l.u.cross(l.v).norm() < 1e-6) {
        r.fail(n["v"], p + ".v", "area light edges u and v must span a rectangle (non-parallel, non-zero)");
      }
    }
    w.lights.push_back(l);
  }

  const YAML::Node ann = root["annotations"];
  if (ann.IsDefined()) {
    r.require_map(ann, "annotations");
    r.known_keys(ann, "annotations", {"doors", "desks"});
    const YAML::Node ad = r.seq(ann, "doors");
    for (size_t i = 0; ad.IsDefined() && i < ad.size(); ++i) {
      const std::string p = index_key("annotations.doors", i);
      r.require_map(ad[i], p);
      r.known_keys(ad[i], p, {"door", "approach", "push_side"});
      DoorAnnotation a;
      a.door = r.req_string(ad[i], "door", p);
      a.approach = r.pose2d(ad[i]["approach"], p + ".approach");
      a.push_side = r.choice(ad[i], "push_side", p, {"positive", "negative"}, "negative");
      w.annotations.doors.push_back(a);
    }
    const YAML::Node ak = r.seq(ann, "desks");
    for (size_t i = 0; ak.IsDefined() && i < ak.size(); ++i) {
      const std::string p = index_key("annotations.desks", i);
      r.require_map(ak[i], p);
      r.known_keys(ak[i], p, {"desk", "top_height", "scan_poses"});
      DeskAnnotation a;
      a.desk = r.req_string(ak[i], "desk", p);
      a.top_height = r.number_or(ak[i], "top_height", p, 0.1, 3.0, 0.75);
      const YAML::Node sp = ak[i]["scan_poses"];
      if (!sp.IsDefined() || !sp.IsSequence()) {
        r.fail(ak[i], p + ".scan_poses", "expected a list of [x, y, yaw], got " + Reader::describe(sp));
      }
      for (size_t j = 0; j < sp.size(); ++j) {
        a.scan_poses.push_back(r.pose2d(sp[j], p + ".scan_poses[" + std::to_string(j) + "]"));
      }
      w.annotations.desks.push_back(a);
    }
  }
  validate_world(w, source_name);
  return w;
}

World load_world(const std::string& path)
{
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error("cannot read world file '" + path + "'");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_world(ss.str(), path);
}

void validate_world(const World& w, const std::string& src)
{
  auto fail = [&](const std::string& key, const std::string& what) {
    throw WorldFormatError(src + ": key '" + key + "': " + what);
  };
  auto need_material = [&](const std::string& key, const std::string& name) {
    if (!w.materials.count(name)) {
      fail(key, "unknown material '" + name + "' (not in 'materials')");
    }
  };
  auto unique = [&](const std::string& list, auto const& items) {
    std::set<std::string> seen;
    for (size_t i = 0; i < items.size(); ++i) {
      if (!seen.insert(items[i].id).second) {
        fail(index_key(list, i) + ".id", "duplicate id '" + items[i].id + "'");
      }
    }
  };
  unique("rooms", w.rooms);
  unique("walls", w.walls);
  unique("doorways", w.doorways);
  unique("doors", w.doors);
  unique("furniture", w.furniture);
  unique("objects", w.objects);
  unique("lights", w.lights);
  for (size_t i = 0; i < w.rooms.size(); ++i) {
    need_material(index_key("rooms", i) + ".floor_material", w.rooms[i].floor_material);
  }
  for (size_t i = 0; i < w.walls.size(); ++i) {
    need_material(index_key("walls", i) + ".material", w.walls[i].material);
  }
  std::set<std::string> doorway_used;
  for (size_t i = 0; i < w.doorways.size(); ++i) {
    const Doorway& d = w.doorways[i];
    const auto it = std::find_if(w.walls.begin(), w.walls.end(), [&](const Wall& x) { return x.id == d.wall; });
    if (it == w.walls.end()) {
      fail(index_key("doorways", i) + ".wall", "unknown wall '" + d.wall + "'");
    }
    const double len = (it->end - it->start).norm();
    if (d.center - d.width / 2 < 0.0 || d.center + d.width / 2 > len) {
      fail(index_key("doorways", i) + ".center",
           "doorway [" + std::to_string(d.center - d.width / 2) + ", " + std::to_string(d.center + d.width / 2) +
             "] does not fit wall '" + d.wall + "' of length " + std::to_string(len));
    }
    if (d.height > it->height) {
      fail(index_key("doorways", i) + ".height", "doorway higher than its wall");
    }
  }
  for (size_t i = 0; i < w.doors.size(); ++i) {
    const Door& d = w.doors[i];
    const std::string p = index_key("doors", i);
    if (std::none_of(w.doorways.begin(), w.doorways.end(), [&](const Doorway& x) { return x.id == d.doorway; })) {
      fail(p + ".doorway", "unknown doorway '" + d.doorway + "'");
    }
    if (!doorway_used.insert(d.doorway).second) {
      fail(p + ".doorway", "doorway '" + d.doorway + "' already has a door");
    }
    need_material(p + ".material", d.material);
    if (d.handle.height > w.doorway(d.doorway).height - 0.1) {
      fail(p + ".handle.height", "handle must be at least 0.1 m below the top of the doorway");
    }
    if (!(d.mass >= 1.0 && d.mass <= 500.0)) {
      fail(p + ".mass", "expected a leaf mass in [1, 500] kg, got " + std::to_string(d.mass));
    }
    if (!(d.hinge_damping >= 0.0 && d.hinge_damping <= 1000.0)) {
      fail(p + ".hinge_damping", "expected [0, 1000] N m s/rad, got " + std::to_string(d.hinge_damping));
    }
    if (!(d.latch_release_angle >= 0.05 && d.latch_release_angle <= kMaxLeverAngle)) {
      fail(p + ".latch_release_angle", "expected [0.05, " + std::to_string(kMaxLeverAngle) + "] rad, got " +
                                           std::to_string(d.latch_release_angle));
    }
    if (!(d.handle.stiffness >= 0.1 && d.handle.stiffness <= 100.0)) {
      fail(p + ".handle.stiffness", "expected [0.1, 100] N m/rad, got " + std::to_string(d.handle.stiffness));
    }
  }
  for (size_t i = 0; i < w.furniture.size(); ++i) {
    const Furniture& f = w.furniture[i];
    need_material(index_key("furniture", i) + ".material", f.material);
    if (!f.room.empty() && std::none_of(w.rooms.begin(), w.rooms.end(), [&](const Room& r) { return r.id == f.room; })) {
      fail(index_key("furniture", i) + ".room", "unknown room '" + f.room + "'");
    }
  }
  for (size_t i = 0; i < w.objects.size(); ++i) {
    const SceneObject& o = w.objects[i];
    if (!o.support.empty() && !w.find_furniture(o.support) &&
        std::none_of(w.walls.begin(), w.walls.end(), [&](const Wall& x) { return x.id == o.support; })) {
      fail(index_key("objects", i) + ".support", "unknown furniture or wall '" + o.support + "'");
    }
  }
  for (size_t i = 0; i < w.annotations.doors.size(); ++i) {
    if (w.door_index(w.annotations.doors[i].door) < 0) {
      fail(index_key("annotations.doors", i) + ".door", "unknown door '" + w.annotations.doors[i].door + "'");
    }
  }
  for (size_t i = 0; i < w.annotations.desks.size(); ++i) {
    if (!w.find_furniture(w.annotations.desks[i].desk)) {
      fail(index_key("annotations.desks", i) + ".desk", "unknown furniture '" + w.annotations.desks[i].desk + "'");
    }
  }
}

namespace
{

std::string num(double v)
{
  if (v == 0.0) {
    return "0";  // also folds -0
  }
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

void emit_vec(YAML::Emitter& e, std::initializer_list<double> vals)
{
  e << YAML::Flow << YAML::BeginSeq;
  for (double v : vals) {
    e << num(v);
  }
  e << YAML::EndSeq;
}

void emit_vec3(YAML::Emitter& e, const Eigen::Vector3d& v)
{
  emit_vec(e, {v.x(), v.y(), v.z()});
}

void emit_pose2d(YAML::Emitter& e, const Pose2D& p)
{
  emit_vec(e, {p.x, p.y, p.yaw});
}

}  // namespace

std::string world_to_yaml(const World& w)
{
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "mantis_world" << YAML::Value << kFormatVersion;
  e << YAML::Key << "name" << YAML::Value << w.name;
  e << YAML::Key << "seed" << YAML::Value << w.seed;

  e << YAML::Key << "materials" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, m] : w.materials) {
    e << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "albedo" << YAML::Value;
    emit_vec3(e, m.albedo);
    e << YAML::Key << "laser_reflectance" << YAML::Value << num(m.laser_reflectance);
    e << YAML::Key << "specular" << YAML::Value << num(m.specular);
    e << YAML::Key << "shininess" << YAML::Value << num(m.shininess);
    e << YAML::EndMap;
  }
  e << YAML::EndMap;

  e << YAML::Key << "rooms" << YAML::Value << YAML::BeginSeq;
  for (const Room& r : w.rooms) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << r.id;
    e << YAML::Key << "kind" << YAML::Value << r.kind;
    e << YAML::Key << "min" << YAML::Value;
    emit_vec(e, {r.min.x(), r.min.y()});
    e << YAML::Key << "max" << YAML::Value;
    emit_vec(e, {r.max.x(), r.max.y()});
    e << YAML::Key << "floor_material" << YAML::Value << r.floor_material << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "walls" << YAML::Value << YAML::BeginSeq;
  for (const Wall& x : w.walls) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << x.id;
    e << YAML::Key << "start" << YAML::Value;
    emit_vec(e, {x.start.x(), x.start.y()});
    e << YAML::Key << "end" << YAML::Value;
    emit_vec(e, {x.end.x(), x.end.y()});
    e << YAML::Key << "thickness" << YAML::Value << num(x.thickness);
    e << YAML::Key << "height" << YAML::Value << num(x.height);
    e << YAML::Key << "material" << YAML::Value << x.material << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "doorways" << YAML::Value << YAML::BeginSeq;
  for (const Doorway& d : w.doorways) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << d.id;
    e << YAML::Key << "wall" << YAML::Value << d.wall;
    e << YAML::Key << "center" << YAML::Value << num(d.center);
    e << YAML::Key << "width" << YAML::Value << num(d.width);
    e << YAML::Key << "height" << YAML::Value << num(d.height) << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "doors" << YAML::Value << YAML::BeginSeq;
  for (const Door& d : w.doors) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << d.id;
    e << YAML::Key << "doorway" << YAML::Value << d.doorway;
    e << YAML::Key << "hinge" << YAML::Value << d.hinge;
    e << YAML::Key << "swing" << YAML::Value << d.swing;
    e << YAML::Key << "thickness" << YAML::Value << num(d.thickness);
    e << YAML::Key << "latched" << YAML::Value << d.latched;
    e << YAML::Key << "locked" << YAML::Value << d.locked;
    e << YAML::Key << "open_angle" << YAML::Value << num(d.open_angle);
    e << YAML::Key << "material" << YAML::Value << d.material;
    // Dynamics fields are written only when they differ from the defaults, so worlds
    // written before they existed stay byte-identical.
    const Door defaults;
    if (d.mass != defaults.mass) {
      e << YAML::Key << "mass" << YAML::Value << num(d.mass);
    }
    if (d.hinge_damping != defaults.hinge_damping) {
      e << YAML::Key << "hinge_damping" << YAML::Value << num(d.hinge_damping);
    }
    if (d.latch_release_angle != defaults.latch_release_angle) {
      e << YAML::Key << "latch_release_angle" << YAML::Value << num(d.latch_release_angle);
    }
    e << YAML::Key << "handle" << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "height" << YAML::Value << num(d.handle.height);
    e << YAML::Key << "length" << YAML::Value << num(d.handle.length);
    e << YAML::Key << "edge_offset" << YAML::Value << num(d.handle.edge_offset);
    e << YAML::Key << "standoff" << YAML::Value << num(d.handle.standoff);
    e << YAML::Key << "diameter" << YAML::Value << num(d.handle.diameter);
    if (d.handle.stiffness != defaults.handle.stiffness) {
      e << YAML::Key << "stiffness" << YAML::Value << num(d.handle.stiffness);
    }
    e << YAML::EndMap << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "furniture" << YAML::Value << YAML::BeginSeq;
  for (const Furniture& f : w.furniture) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << f.id;
    e << YAML::Key << "type" << YAML::Value << f.type;
    if (!f.room.empty()) {
      e << YAML::Key << "room" << YAML::Value << f.room;
    }
    e << YAML::Key << "pose" << YAML::Value;
    emit_pose2d(e, f.pose);
    e << YAML::Key << "size" << YAML::Value;
    emit_vec3(e, f.size);
    e << YAML::Key << "material" << YAML::Value << f.material << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "objects" << YAML::Value << YAML::BeginSeq;
  for (const SceneObject& o : w.objects) {
    e << YAML::BeginMap << YAML::Key << "id" << YAML::Value << o.id;
    e << YAML::Key << "class" << YAML::Value << o.object_class;
    if (!o.support.empty()) {
      e << YAML::Key << "support" << YAML::Value << o.support;
    }
    e << YAML::Key << "seed" << YAML::Value << o.seed;
    e << YAML::Key << "pose" << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "xyz" << YAML::Value;
    emit_vec3(e, o.pose.position);
    e << YAML::Key << "rpy" << YAML::Value;
    emit_vec(e, {o.pose.roll, o.pose.pitch, o.pose.yaw});
    e << YAML::EndMap;
    e << YAML::Key << "params" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (const auto& [k, v] : o.params) {
      e << YAML::Key << k << YAML::Value << num(v);
    }
    e << YAML::EndMap << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "ambient" << YAML::Value << YAML::Flow << YAML::BeginMap;
  e << YAML::Key << "color" << YAML::Value;
  emit_vec3(e, w.ambient.color);
  e << YAML::Key << "intensity" << YAML::Value << num(w.ambient.intensity) << YAML::EndMap;

  e << YAML::Key << "lights" << YAML::Value << YAML::BeginSeq;
  for (const Light& l : w.lights) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << l.id;
    e << YAML::Key << "kind" << YAML::Value << l.kind;
    e << YAML::Key << "position" << YAML::Value;
    emit_vec3(e, l.position);
    e << YAML::Key << "color" << YAML::Value;
    emit_vec3(e, l.color);
    e << YAML::Key << "intensity" << YAML::Value << num(l.intensity);
    if (l.kind == "point") {
      e << YAML::Key << "radius" << YAML::Value << num(l.radius);
    } else {
      e << YAML::Key << "u" << YAML::Value;
      emit_vec3(e, l.u);
      e << YAML::Key << "v" << YAML::Value;
      emit_vec3(e, l.v);
    }
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;

  e << YAML::Key << "annotations" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "doors" << YAML::Value << YAML::BeginSeq;
  for (const DoorAnnotation& a : w.annotations.doors) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "door" << YAML::Value << a.door;
    e << YAML::Key << "approach" << YAML::Value;
    emit_pose2d(e, a.approach);
    e << YAML::Key << "push_side" << YAML::Value << a.push_side << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::Key << "desks" << YAML::Value << YAML::BeginSeq;
  for (const DeskAnnotation& a : w.annotations.desks) {
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "desk" << YAML::Value << a.desk;
    e << YAML::Key << "top_height" << YAML::Value << num(a.top_height);
    e << YAML::Key << "scan_poses" << YAML::Value << YAML::BeginSeq;
    for (const Pose2D& p : a.scan_poses) {
      emit_pose2d(e, p);
    }
    e << YAML::EndSeq << YAML::EndMap;
  }
  e << YAML::EndSeq;
  e << YAML::EndMap;
  e << YAML::EndMap;
  if (!e.good()) {
    throw std::logic_error("world_to_yaml: YAML emitter error: " + e.GetLastError());
  }
  return std::string("# Mantis world (format: src/mantis_sim/WORLD_FORMAT.md)\n") + e.c_str() + "\n";
}

void save_world(const World& world, const std::string& path)
{
  const std::string text = world_to_yaml(world);
  std::ofstream out(path, std::ios::binary);
  if (!out) {
    throw std::runtime_error("cannot write world file '" + path + "'");
  }
  out << text;
  if (!out) {
    throw std::runtime_error("error while writing world file '" + path + "'");
  }
}

}  // namespace mantis_sim
