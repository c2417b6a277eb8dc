#include "mantis_sim/generator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "mantis_sim/objects.hpp"
#include "mantis_sim/world_yaml.hpp"

namespace mantis_sim
{
namespace
{

double r4(double v)
{
  const double r = std::round(v * 1e4) / 1e4;
  return r == 0.0 ? 0.0 : r;
}

std::string numbered(const std::string& prefix, int i)
{
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s%02d", prefix.c_str(), i);
  return buf;
}

Material material(const std::string& name, Eigen::Vector3d albedo, double laser, double spec, double shin)
{
  Material m;
  m.name = name;
  m.albedo = albedo;
  m.laser_reflectance = laser;
  m.specular = spec;
  m.shininess = shin;
  return m;
}

/// Oriented footprint on a desk top, in desk coordinates.
struct Footprint
{
  Eigen::Vector2d c;
  Eigen::Vector2d half;
  double yaw;
};

bool overlap(const Footprint& a, const Footprint& b)
{
  const Eigen::Vector2d axes[4] = {{std::cos(a.yaw), std::sin(a.yaw)},
                                   {-std::sin(a.yaw), std::cos(a.yaw)},
                                   {std::cos(b.yaw), std::sin(b.yaw)},
                                   {-std::sin(b.yaw), std::cos(b.yaw)}};
  const Eigen::Vector2d d = b.c - a.c;
  for (const Eigen::Vector2d& ax : axes) {
    auto extent = [&](const Footprint& f) {
      const Eigen::Vector2d ux(std::cos(f.yaw), std::sin(f.yaw));
      const Eigen::Vector2d uy(-std::sin(f.yaw), std::cos(f.yaw));
      return f.half.x() * std::abs(ax.dot(ux)) + f.half.y() * std::abs(ax.dot(uy));
    };
    if (std::abs(d.dot(ax)) > extent(a) + extent(b) + 0.004) {
      return false;
    }
  }
  return true;
}

struct DeskSlot
{
  const Furniture* desk;
  std::vector<Footprint> used;
};

}  // namespace

void GeneratorParams::validate() const
{
  auto bad = [](const std::string& f, const std::string& what) {
    throw std::invalid_argument("GeneratorParams." + f + ": " + what);
  };
  if (offices < 1 || offices > 32) {
    bad("offices", "expected 1..32, got " + std::to_string(offices));
  }
  if (mugs < -1 || mugs > 40 * offices) {
    bad("mugs", "expected -1 (default) or 0.." + std::to_string(40 * offices));
  }
  if (paper_cups < -1 || paper_cups > 40 * offices) {
    bad("paper_cups", "expected -1 (default) or 0.." + std::to_string(40 * offices));
  }
  if (staplers < -1 || staplers > 20 * offices) {
    bad("staplers", "expected -1 (default) or 0.." + std::to_string(20 * offices));
  }
  if (distractors_per_desk < 0 || distractors_per_desk > 12) {
    bad("distractors_per_desk", "expected 0..12");
  }
  if (!(office_width >= 3.5 && office_width <= 8.0)) {
    bad("office_width", "expected [3.5, 8] m");
  }
  if (!(office_depth >= 3.5 && office_depth <= 8.0)) {
    bad("office_depth", "expected [3.5, 8] m");
  }
  if (!(corridor_width >= 1.5 && corridor_width <= 4.0)) {
    bad("corridor_width", "expected [1.5, 4] m");
  }
  if (!(latched_fraction >= 0 && latched_fraction <= 1)) {
    bad("latched_fraction", "expected [0, 1]");
  }
}

World generate_world(const GeneratorParams& P)
{
  P.validate();
  std::mt19937 rng(P.seed);
  std::uniform_real_distribution<double> U01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * U01(rng); };

  World w;
  w.name = "office" + std::to_string(P.offices) + "_seed" + std::to_string(P.seed);
  w.seed = P.seed;
  w.materials["wall_paint"] = material("wall_paint", {0.78, 0.77, 0.72}, 0.75, 0.0, 10);
  w.materials["carpet"] = material("carpet", {0.32, 0.33, 0.36}, 0.3, 0.0, 10);
  w.materials["corridor_floor"] = material("corridor_floor", {0.55, 0.52, 0.48}, 0.5, 0.15, 30);
  w.materials["door_wood"] = material("door_wood", {0.55, 0.38, 0.22}, 0.4, 0.1, 30);
  w.materials["desk_laminate"] = material("desk_laminate", {0.7, 0.62, 0.5}, 0.6, 0.1, 40);
  w.materials["desk_white"] = material("desk_white", {0.85, 0.85, 0.82}, 0.8, 0.1, 40);
  w.materials["shelf_wood"] = material("shelf_wood", {0.5, 0.36, 0.24}, 0.35, 0.05, 20);
  w.materials["chair_fabric"] = material("chair_fabric", {0.15, 0.18, 0.3}, 0.12, 0.0, 10);
  w.materials["cabinet_metal"] = material("cabinet_metal", {0.6, 0.62, 0.65}, 0.45, 0.4, 60);

  const double Wo = P.office_width;
  const double D = P.office_depth;
  const double C = P.corridor_width;
  const double t = 0.12;
  const double H = 2.6;
  const int north = (P.offices + 1) / 2;
  const int south = P.offices / 2;
  const double L = north * Wo;

  w.rooms.push_back(Room{"corridor", "corridor", {0.0, 0.0}, {L, C}, "corridor_floor"});
  auto wall = [&](const std::string& id, Eigen::Vector2d a, Eigen::Vector2d b) {
    w.walls.push_back(Wall{id, a, b, t, H, "wall_paint"});
  };
  wall("corridor_south", {0.0, 0.0}, {L, 0.0});
  wall("corridor_north", {0.0, C}, {L, C});
  wall("west", {0.0, south > 0 ? -D : 0.0}, {0.0, C + D});
  wall("east", {L, C + D}, {L, south > 0 ? -D : 0.0});
  wall("north_outer", {0.0, C + D}, {L, C + D});
  if (south > 0) {
    wall("south_outer", {0.0, -D}, {L, -D});
  }
  for (int k = 1; k < north; ++k) {
    wall(numbered("divider_n", k), {k * Wo, C}, {k * Wo, C + D});
  }
  for (int k = 1; k < north && south > 0; ++k) {
    wall(numbered("divider_s", k), {k * Wo, -D}, {k * Wo, 0.0});
  }

  int desk_count = 0;
  int poster_count = 0;
  std::vector<Furniture> desks;
  std::vector<SceneObject> wall_objects;
  for (int o = 0; o < P.offices; ++o) {
    const bool is_north = o % 2 == 0;
    const int col = o / 2;
    const double s = is_north ? 1.0 : -1.0;
    const double x0 = col * Wo;
    const double yc = is_north ? C : 0.0;
    // Office coordinates (a along the corridor from x0, b into the office from the corridor wall).
    auto to_world = [&](double a, double b) { return Eigen::Vector2d(r4(x0 + a), r4(yc + s * b)); };
    auto yaw_world = [&](double theta) { return r4(std::atan2(s * std::sin(theta), std::cos(theta))); };
    const std::string room_id = numbered("office", o);
    const Eigen::Vector2d c0 = to_world(0, 0);
    const Eigen::Vector2d c1 = to_world(Wo, D);
    w.rooms.push_back(Room{room_id, "office", c0.cwiseMin(c1), c0.cwiseMax(c1), "carpet"});

    // Doorway and door in the corridor wall.
    const std::string wall_id = is_north ? "corridor_north" : "corridor_south";
    const double door_a = r4(uni(0.7, 0.95));
    w.doorways.push_back(Doorway{numbered("doorway", o), wall_id, r4(x0 + door_a), 0.9, 2.05});
    Door door;
    door.id = numbered("door", o);
    door.doorway = numbered("doorway", o);
    door.hinge = U01(rng) < 0.5 ? "start" : "end";
    // Both corridor walls run along +x, so their normal is +y: north offices lie on the
    // positive side, south offices on the negative side. Doors open into the office.
    door.swing = is_north ? "positive" : "negative";
    door.latched = U01(rng) < P.latched_fraction;
    door.locked = false;
    door.open_angle = 0.0;
    door.material = "door_wood";
    door.handle.height = r4(uni(0.95, 1.05));
    w.doors.push_back(door);
    const Eigen::Vector2d approach = to_world(door_a, -0.85);
    w.annotations.doors.push_back(
      DoorAnnotation{door.id, {approach.x(), approach.y(), yaw_world(M_PI / 2)}, is_north ? "negative" : "positive"});

    // Desk 1 against the back wall, desk 2 against the far side wall.
    const bool white = U01(rng) < 0.5;
    Furniture d1;
    d1.id = numbered("desk", desk_count++);
    d1.type = "desk";
    d1.room = room_id;
    d1.material = white ? "desk_white" : "desk_laminate";
    d1.size = {r4(uni(0.7, 0.8)), r4(uni(1.2, 1.6)), r4(uni(0.72, 0.76))};
    const double a1 = uni(0.4 + d1.size.y() / 2, Wo - 1.0 - d1.size.y() / 2);
    const double b1 = D - t / 2 - d1.size.x() / 2 - 0.02;
    const Eigen::Vector2d p1 = to_world(a1, b1);
    d1.pose = {p1.x(), p1.y(), yaw_world(-M_PI / 2)};
    Furniture d2;
    d2.id = numbered("desk", desk_count++);
    d2.type = "desk";
    d2.room = room_id;
    d2.material = white ? "desk_laminate" : "desk_white";
    d2.size = {r4(uni(0.7, 0.8)), r4(uni(1.2, 1.6)), r4(uni(0.72, 0.76))};
    const double a2 = Wo - t / 2 - d2.size.x() / 2 - 0.02;
    const double b2 = uni(1.0 + d2.size.y() / 2, std::min(2.8, D - 0.1 - d2.size.y() / 2));
    const Eigen::Vector2d p2 = to_world(a2, b2);
    d2.pose = {p2.x(), p2.y(), yaw_world(M_PI)};
    for (const Furniture* d : {&d1, &d2}) {
      w.furniture.push_back(*d);
      desks.push_back(*d);
      // Chair tucked under the desk at one end, drawer cabinet under the other end.
      const Eigen::Matrix2d R = Eigen::Rotation2Dd(d->pose.yaw).toRotationMatrix();
      const double side = U01(rng) < 0.5 ? 1.0 : -1.0;
      const Eigen::Vector2d dp(d->pose.x, d->pose.y);
      const Eigen::Vector2d chair = dp + R * Eigen::Vector2d(d->size.x() / 2 - 0.2, side * (d->size.y() / 2 - 0.35));
      Furniture ch;
      ch.id = d->id + "_chair";
      ch.type = "chair";
      ch.room = room_id;
      ch.material = "chair_fabric";
      ch.size = {0.44, 0.44, 0.46};
      ch.pose = {r4(chair.x()), r4(chair.y()), r4(d->pose.yaw + uni(-0.3, 0.3))};
      w.furniture.push_back(ch);
      const Eigen::Vector2d cab = dp + R * Eigen::Vector2d(-0.02, -side * (d->size.y() / 2 - 0.3));
      Furniture cb;
      cb.id = d->id + "_drawers";
      cb.type = "cabinet";
      cb.room = room_id;
      cb.material = "cabinet_metal";
      cb.size = {r4(d->size.x() - 0.15), 0.4, r4(d->size.z() - 0.12)};
      cb.pose = {r4(cab.x()), r4(cab.y()), d->pose.yaw};
      w.furniture.push_back(cb);
      // Scan poses: 1.0 m in front of the desk centre, facing it; wide desks get two more.
      DeskAnnotation ann;
      ann.desk = d->id;
      ann.top_height = d->size.z();
      const double yaw_face = r4(std::atan2(std::sin(d->pose.yaw + M_PI), std::cos(d->pose.yaw + M_PI)));
      for (double off : {0.0, -0.35, 0.35}) {
        if (off != 0.0 && d->size.y() < 1.3) {
          continue;
        }
        const Eigen::Vector2d sp = dp + R * Eigen::Vector2d(d->size.x() / 2 + 0.65, off);
        ann.scan_poses.push_back({r4(sp.x()), r4(sp.y()), yaw_face});
      }
      w.annotations.desks.push_back(ann);
    }
    // Shelf against the door-side wall.
    Furniture sh;
    sh.id = numbered("shelf", o);
    sh.type = "shelf";
    sh.room = room_id;
    sh.material = "shelf_wood";
    sh.size = {0.35, r4(uni(0.8, 1.0)), r4(uni(1.6, 2.0))};
    const Eigen::Vector2d ps = to_world(t / 2 + sh.size.x() / 2 + 0.01, uni(1.3 + sh.size.y() / 2, 2.4));
    sh.pose = {ps.x(), ps.y(), yaw_world(0.0)};
    w.furniture.push_back(sh);

    // Posters (pictures of mugs/cups): above desk 1 on the back wall, and on the corridor wall.
    for (int k = 0; k < 2; ++k) {
      SceneObject po;
      po.id = numbered("poster_", poster_count++);
      po.object_class = "poster";
      po.seed = static_cast<unsigned>(rng());
      po.params = sample_object_params("poster", po.seed);
      const double pw = po.params["width"];
      Eigen::Vector2d pp;
      double theta;
      if (k == 0) {
        pp = to_world(std::clamp(a1 + uni(-0.3, 0.3), pw / 2 + 0.1, Wo - pw / 2 - 0.1), D - t / 2 - 0.003);
        theta = -M_PI / 2;
      } else {
        pp = to_world(uni(1.5 + pw / 2, Wo - 0.2 - pw / 2), t / 2 + 0.003);
        theta = M_PI / 2;
      }
      po.pose.position = Eigen::Vector3d(pp.x(), pp.y(), r4(uni(1.15, 1.35)));
      po.pose.yaw = yaw_world(theta);
      po.support = k == 0 ? "north_outer" : wall_id;
      if (k == 0 && !is_north) {
        po.support = "south_outer";
      }
      wall_objects.push_back(po);
    }

    // Lights: ceiling panel, window on the outer wall.
    const Eigen::Vector2d lc = to_world(Wo / 2, D / 2);
    w.lights.push_back(Light{numbered("ceiling_light", o), "area", {lc.x(), lc.y(), H - 0.03}, {1.0, 0.97, 0.9},
                             10.0, 0.0, {0.3, 0, 0}, {0, -0.3, 0}});
    const Eigen::Vector2d wc = to_world(Wo / 2, D - t / 2 - 0.02);
    w.lights.push_back(Light{numbered("window", o), "window", {wc.x(), wc.y(), 1.6}, {0.85, 0.9, 1.0}, 2.5, 0.0,
                             {s * 0.6, 0, 0}, {0, 0, 0.5}});
  }
  for (int k = 0; k * 3.0 + 1.5 < L; ++k) {
    w.lights.push_back(
      Light{numbered("corridor_light", k), "point", {r4(k * 3.0 + 1.5), C / 2, 2.4}, {1.0, 0.95, 0.85}, 1.6, 0.05, {}, {}});
  }
  w.ambient.color = {1.0, 1.0, 1.0};
  w.ambient.intensity = 0.12;

  // Objects on desks.
  const int n_mugs = P.mugs >= 0 ? P.mugs : (25 * P.offices + 2) / 4;
  const int n_cups = P.paper_cups >= 0 ? P.paper_cups : (10 * P.offices + 2) / 4;
  const int n_staplers = P.staplers >= 0 ? P.staplers : (3 * P.offices + 1) / 2;
  std::vector<DeskSlot> slots;
  for (const Furniture& d : desks) {
    slots.push_back(DeskSlot{w.find_furniture(d.id), {}});
  }
  std::map<std::string, int> class_counter;
  std::vector<SceneObject> objects;
  // Tries to put one object on desk `slot`; `fixed` gives a preferred desk-frame position.
  auto place = [&](DeskSlot& slot, const std::string& cls, int attempts, const Eigen::Vector2d* fixed,
                   double fixed_yaw) -> bool {
    const Furniture& d = *slot.desk;
    SceneObject o;
    o.object_class = cls;
    o.seed = static_cast<unsigned>(rng());
    o.params = sample_object_params(cls, o.seed);
    const Mesh mesh = make_object_mesh(o);
    const auto [lo, hi] = mesh.bounds();
    const Eigen::Vector2d half((hi.x() - lo.x()) / 2, (hi.y() - lo.y()) / 2);
    const Eigen::Vector2d mid((hi.x() + lo.x()) / 2, (hi.y() + lo.y()) / 2);
    const double hx = d.size.x() / 2;
    const double hy = d.size.y() / 2;
    for (int a = 0; a < attempts; ++a) {
      Footprint f;
      const double yaw = fixed ? fixed_yaw : uni(-M_PI, M_PI);
      const Eigen::Matrix2d Ro = Eigen::Rotation2Dd(yaw).toRotationMatrix();
      const Eigen::Vector2d origin = fixed ? *fixed : Eigen::Vector2d(uni(-hx, hx), uni(-hy, hy));
      f.c = origin + Ro * mid;
      f.half = half;
      f.yaw = yaw;
      // Extent of the rotated footprint along the desk axes; allow up to 25 % overhang at the edges.
      const double ex = half.x() * std::abs(std::cos(yaw)) + half.y() * std::abs(std::sin(yaw));
      const double ey = half.x() * std::abs(std::sin(yaw)) + half.y() * std::abs(std::cos(yaw));
      if (std::abs(f.c.x()) > hx - 0.5 * ex || std::abs(f.c.y()) > hy - 0.5 * ey) {
        continue;
      }
      if (std::any_of(slot.used.begin(), slot.used.end(), [&](const Footprint& g) { return overlap(f, g); })) {
        continue;
      }
      slot.used.push_back(f);
      const Eigen::Matrix2d Rd = Eigen::Rotation2Dd(d.pose.yaw).toRotationMatrix();
      const Eigen::Vector2d pw = Eigen::Vector2d(d.pose.x, d.pose.y) + Rd * origin;
      o.pose.position = Eigen::Vector3d(r4(pw.x()), r4(pw.y()), d.size.z());
      o.pose.yaw = r4(std::atan2(std::sin(d.pose.yaw + yaw), std::cos(d.pose.yaw + yaw)));
      o.support = d.id;
      o.id = numbered(cls + "_", class_counter[cls]++);
      objects.push_back(o);
      return true;
    }
    return false;
  };
  for (DeskSlot& slot : slots) {
    const double hx = slot.desk->size.x() / 2;
    const Eigen::Vector2d mon(-hx + 0.16, uni(-0.2, 0.2));
    place(slot, "monitor", 1, &mon, 0.0);
    const Eigen::Vector2d kb(hx - 0.2, mon.y() + uni(-0.1, 0.1));
    place(slot, "keyboard", 1, &kb, 0.0);
  }
  std::vector<std::string> targets;
  targets.insert(targets.end(), n_mugs, "mug");
  targets.insert(targets.end(), n_cups, "paper_cup");
  targets.insert(targets.end(), n_staplers, "stapler");
  std::shuffle(targets.begin(), targets.end(), rng);
  for (size_t i = 0; i < targets.size(); ++i) {
    bool ok = false;
    for (size_t k = 0; k < slots.size() && !ok; ++k) {
      ok = place(slots[(i + k) % slots.size()], targets[i], 300, nullptr, 0.0);
    }
    if (!ok) {
      throw std::runtime_error("generate_world: could not place " + targets[i] + " #" + std::to_string(i) +
                               " on any desk (seed " + std::to_string(P.seed) + "); use fewer objects or more offices");
    }
  }
  const std::vector<std::string> distractors = {"can", "glass", "bottle", "book", "box", "tape_dispenser", "phone"};
  for (DeskSlot& slot : slots) {
    for (int k = 0; k < P.distractors_per_desk; ++k) {
      place(slot, distractors[rng() % distractors.size()], 100, nullptr, 0.0);
    }
  }
  w.objects = std::move(objects);
  w.objects.insert(w.objects.end(), wall_objects.begin(), wall_objects.end());
  validate_world(w, "generate_world(seed " + std::to_string(P.seed) + ")");
  return w;
}

}  // namespace mantis_sim
