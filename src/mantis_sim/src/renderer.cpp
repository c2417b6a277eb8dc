#include "mantis_sim/renderer.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "mantis_sim/objects.hpp"
#include "mantis_sim/world_yaml.hpp"
#include "parallel.hpp"
#include "scene_meshes.hpp"

namespace mantis_sim
{
namespace
{

using detail::hash64;
using detail::hash_uniform;

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Geom
{
  Mesh mesh;
  uint8_t class_id = 0;
  int instance_id = 0;  ///< object index + 1 for objects (flattened into the top scene), 0 otherwise
};

Mesh transformed(Mesh m, const Eigen::Matrix3d& R, const Eigen::Vector3d& t)
{
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f tf = t.cast<float>();
  for (auto& v : m.vertices) {
    v = Rf * v + tf;
  }
  for (auto& n : m.normals) {
    n = Rf * n;
  }
  return m;
}

struct Instance
{
  RTCScene scene = nullptr;
  RTCGeometry geometry = nullptr;  ///< the instance geometry in the top scene
  std::vector<Geom> geoms;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  int object_index = -1;
  int door_index = -1;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
};

/// The parts of an Embree hit the shading needs (from single rays or packets).
struct HitRecord
{
  unsigned geom_id = RTC_INVALID_GEOMETRY_ID;
  unsigned inst_id = RTC_INVALID_GEOMETRY_ID;
  unsigned prim_id = 0;
  float u = 0;
  float v = 0;
  Eigen::Vector3d ng = Eigen::Vector3d::Zero();
};

HitRecord record(const RTCRayHit& rh)
{
  return {rh.hit.geomID, rh.hit.instID[0], rh.hit.primID, rh.hit.u, rh.hit.v,
          Eigen::Vector3d(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z)};
}

HitRecord record(const RTCRayHit8& rh, int k)
{
  return {rh.hit.geomID[k], rh.hit.instID[0][k], rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k],
          Eigen::Vector3d(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k])};
}

/// Shading inputs at a hit (a Material without its name, cheap to copy).
struct Shade
{
  Eigen::Vector3d albedo;
  double laser_reflectance = 0;
  double specular = 0;
  double shininess = 1;
};

struct TopEntry
{
  bool is_instance = false;
  int index = 0;
};

/// sRGB-like tone curve lookup, indexed by sqrt(linear) for precision in the darks.
struct ToneLut
{
  static constexpr int kSize = 4096;
  float table[kSize + 1];
  ToneLut()
  {
    for (int i = 0; i <= kSize; ++i) {
      const double lin = std::pow(static_cast<double>(i) / kSize, 2.0);
      table[i] = static_cast<float>(255.0 * std::pow(lin, 1.0 / 2.2));
    }
  }
  float operator()(float lin) const
  {
    if (!(lin > 0.0f)) {
      return 0.0f;
    }
    if (lin >= 1.0f) {
      return 255.0f;
    }
    return table[static_cast<int>(std::sqrt(lin) * kSize + 0.5f)];
  }
};

const ToneLut& tone_lut()
{
  static const ToneLut lut;
  return lut;
}

const float* srgb_to_linear_lut()
{
  static const auto lut = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      t[i] = static_cast<float>(std::pow(i / 255.0, 2.2));
    }
    return t;
  }();
  return lut.data();
}

RTCGeometry make_triangles(RTCDevice dev, const Mesh& mesh)
{
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(
    rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    v[3 * i] = mesh.vertices[i].x();
    v[3 * i + 1] = mesh.vertices[i].y();
    v[3 * i + 2] = mesh.vertices[i].z();
  }
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), mesh.triangles.size()));
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    idx[3 * i] = mesh.triangles[i][0];
    idx[3 * i + 1] = mesh.triangles[i][1];
    idx[3 * i + 2] = mesh.triangles[i][2];
  }
  rtcCommitGeometry(g);
  return g;
}

void set_transform(RTCGeometry g, const Eigen::Matrix3d& R, const Eigen::Vector3d& t)
{
  float xfm[12];
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      xfm[3 * c + r] = static_cast<float>(R(r, c));
    }
  }
  xfm[9] = static_cast<float>(t.x());
  xfm[10] = static_cast<float>(t.y());
  xfm[11] = static_cast<float>(t.z());
  rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
  rtcCommitGeometry(g);
}

void init_ray(RTCRay& r, const Eigen::Vector3d& o, const Eigen::Vector3d& d, float tnear, float tfar)
{
  r.org_x = static_cast<float>(o.x());
  r.org_y = static_cast<float>(o.y());
  r.org_z = static_cast<float>(o.z());
  r.dir_x = static_cast<float>(d.x());
  r.dir_y = static_cast<float>(d.y());
  r.dir_z = static_cast<float>(d.z());
  r.tnear = tnear;
  r.tfar = tfar;
  r.time = 0.0f;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
}

struct LightPrep
{
  int kind = 0;  // 0 point, 1 area
  Eigen::Vector3d position;
  Eigen::Vector3d power;  // color * intensity
  double radius = 0.0;
  Eigen::Vector3d u, v, normal;
  double area = 0.0;
  int room = -1;
};

int find_room(const std::vector<Room>& rooms, double x, double y)
{
  for (size_t i = 0; i < rooms.size(); ++i) {
    const Room& r = rooms[i];
    if (x >= r.min.x() && x <= r.max.x() && y >= r.min.y() && y <= r.max.y()) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

struct Renderer::Impl
{
  World world;
  int threads = 2;
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<Geom> statics;
  std::vector<Instance> instances;
  std::vector<TopEntry> top_entries;
  std::vector<int> door_instance;
  size_t triangles = 0;

  mutable std::mutex ray_mutex;
  mutable CameraIntrinsics ray_intrinsics;
  mutable std::shared_ptr<const std::vector<Eigen::Vector3f>> ray_table;

  ~Impl()
  {
    for (Instance& in : instances) {
      if (in.scene) {
        rtcReleaseScene(in.scene);
      }
    }
    if (top) {
      rtcReleaseScene(top);
    }
    if (device) {
      rtcReleaseDevice(device);
    }
  }

  void add_static(Mesh mesh, uint8_t cls, int instance_id = 0)
  {
    if (mesh.triangles.empty()) {
      return;
    }
    RTCGeometry g = make_triangles(device, mesh);
    const unsigned id = rtcAttachGeometry(top, g);
    rtcReleaseGeometry(g);
    if (top_entries.size() <= id) {
      top_entries.resize(id + 1);
    }
    top_entries[id] = {false, static_cast<int>(statics.size())};
    triangles += mesh.triangles.size();
    statics.push_back(Geom{std::move(mesh), cls, instance_id});
  }

  /// Adds an instanced scene; `attach` = false keeps it out of the top scene (objects are
  /// flattened into the top scene for speed and use their own scene only for the object-alone pass).
  void add_instance(Instance in, bool attach)
  {
    in.scene = rtcNewScene(device);
    bool first = true;
    for (const Geom& g : in.geoms) {
      if (g.mesh.triangles.empty()) {
        continue;
      }
      RTCGeometry tg = make_triangles(device, g.mesh);
      rtcAttachGeometry(in.scene, tg);
      rtcReleaseGeometry(tg);
      if (attach) {
        triangles += g.mesh.triangles.size();
      }
      const auto [lo, hi] = g.mesh.bounds();
      if (first) {
        in.lo = lo.cast<double>();
        in.hi = hi.cast<double>();
        first = false;
      } else {
        in.lo = in.lo.cwiseMin(lo.cast<double>());
        in.hi = in.hi.cwiseMax(hi.cast<double>());
      }
    }
    rtcCommitScene(in.scene);
    if (attach) {
      in.geometry = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(in.geometry, in.scene);
      set_transform(in.geometry, in.R, in.t);
      const unsigned id = rtcAttachGeometry(top, in.geometry);
      rtcReleaseGeometry(in.geometry);  // the scene keeps it alive
      if (top_entries.size() <= id) {
        top_entries.resize(id + 1);
      }
      top_entries[id] = {true, static_cast<int>(instances.size())};
    }
    if (in.door_index >= 0) {
      door_instance[in.door_index] = static_cast<int>(instances.size());
    }
    instances.push_back(std::move(in));
  }

  Eigen::Matrix3d door_rotation(size_t i) const
  {
    const DoorGeometry g = door_geometry(world, world.doors[i]);
    return Eigen::AngleAxisd(g.leaf_yaw(world.doors[i].open_angle), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  }

  /// Resolved hit: geometry, instance (or null), primitive and barycentrics.
  struct Resolved
  {
    const Geom* geom = nullptr;
    const Instance* inst = nullptr;
    int instance_id = 0;
  };

  Resolved resolve(const HitRecord& h) const
  {
    Resolved r;
    if (h.inst_id != RTC_INVALID_GEOMETRY_ID) {
      const TopEntry& e = top_entries[h.inst_id];
      r.inst = &instances[e.index];
      r.geom = &r.inst->geoms[h.geom_id];
      r.instance_id = r.inst->object_index + 1;
    } else {
      r.geom = &statics[top_entries[h.geom_id].index];
      r.instance_id = r.geom->instance_id;
    }
    return r;
  }

  /// Shading normal (world frame, facing -dir) and material with texture applied.
  void surface(const HitRecord& h, const Resolved& r, const Eigen::Vector3d& dir, Eigen::Vector3d& normal,
               Shade& material) const
  {
    const Mesh& m = r.geom->mesh;
    const auto& tri = m.triangles[h.prim_id];
    const float bu = h.u;
    const float bv = h.v;
    const float bw = 1.0f - bu - bv;
    Eigen::Vector3f n = bw * m.normals[tri[0]] + bu * m.normals[tri[1]] + bv * m.normals[tri[2]];
    Eigen::Vector3d nd = n.cast<double>();
    Eigen::Vector3d ng = h.ng;
    if (r.inst) {
      nd = r.inst->R * nd;
      ng = r.inst->R * ng;  // Embree reports Ng of instanced geometry in object space
    }
    // The geometric normal decides the side; the shading normal is flipped to match it.
    if (ng.dot(dir) > 0) {
      ng = -ng;
    }
    if (nd.dot(ng) < 0) {
      nd = -nd;
    }
    const double len = nd.norm();
    normal = len > 1e-12 ? Eigen::Vector3d(nd / len) : ng.normalized();
    const Surface& s = m.surfaces[m.triangle_surface[h.prim_id]];
    material.albedo = s.material.albedo;
    material.laser_reflectance = s.material.laser_reflectance;
    material.specular = s.material.specular;
    material.shininess = s.material.shininess;
    if (s.texture >= 0) {
      const Texture& tx = m.textures[s.texture];
      const Eigen::Vector2f uv = bw * m.uvs[tri[0]] + bu * m.uvs[tri[1]] + bv * m.uvs[tri[2]];
      const float fu = uv.x() - std::floor(uv.x());
      const float fv = std::clamp(uv.y(), 0.0f, 1.0f);
      const int x = std::min(tx.width - 1, static_cast<int>(fu * tx.width));
      const int y = std::min(tx.height - 1, static_cast<int>((1.0f - fv) * tx.height));
      const uint8_t* p = &tx.rgb[(static_cast<size_t>(y) * tx.width + x) * 3];
      const float* lut = srgb_to_linear_lut();
      material.albedo = Eigen::Vector3d(lut[p[0]], lut[p[1]], lut[p[2]]);
    }
  }

  /// Camera ray directions (x, y, 1) per pixel, cached for the last intrinsics used.
  /// Returned by shared pointer so a concurrent render with other intrinsics cannot pull it away.
  std::shared_ptr<const std::vector<Eigen::Vector3f>> rays(const CameraIntrinsics& k) const
  {
    const std::lock_guard<std::mutex> lock(ray_mutex);
    const bool same = ray_table && k.width == ray_intrinsics.width && k.height == ray_intrinsics.height &&
                      k.fx == ray_intrinsics.fx && k.fy == ray_intrinsics.fy && k.cx == ray_intrinsics.cx &&
                      k.cy == ray_intrinsics.cy && k.distortion == ray_intrinsics.distortion;
    if (!same) {
      auto table = std::make_shared<std::vector<Eigen::Vector3f>>(static_cast<size_t>(k.width) * k.height);
      for (int v = 0; v < k.height; ++v) {
        for (int u = 0; u < k.width; ++u) {
          (*table)[static_cast<size_t>(v) * k.width + u] = k.ray(u, v).cast<float>();
        }
      }
      ray_table = std::move(table);
      ray_intrinsics = k;
    }
    return ray_table;
  }
};

Renderer::Renderer(const World& world, int threads) : impl_(std::make_unique<Impl>())
{
  validate_world(world, "Renderer world '" + world.name + "'");
  if (threads < 1 || threads > 256) {
    throw std::invalid_argument("Renderer: threads must be 1..256, got " + std::to_string(threads));
  }
  Impl& I = *impl_;
  I.world = world;
  I.threads = threads;
  const std::string cfg = "threads=" + std::to_string(threads) + ",set_affinity=0";
  I.device = rtcNewDevice(cfg.c_str());
  if (!I.device) {
    throw std::runtime_error("Renderer: rtcNewDevice failed (Embree error " +
                             std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  }
  I.top = rtcNewScene(I.device);
  rtcSetSceneBuildQuality(I.top, RTC_BUILD_QUALITY_HIGH);
  I.add_static(detail::wall_mesh(world), kClassWall);
  I.add_static(detail::floor_mesh(world), kClassFloor);
  I.add_static(detail::ceiling_mesh(world), kClassCeiling);
  I.add_static(detail::furniture_mesh(world), kClassFurniture);
  I.door_instance.assign(world.doors.size(), -1);
  for (size_t i = 0; i < world.doors.size(); ++i) {
    Instance in;
    in.geoms.push_back(Geom{detail::door_leaf_mesh(world, world.doors[i]), kClassDoor});
    in.geoms.push_back(Geom{detail::door_handle_mesh(world, world.doors[i]), kClassDoorHandle});
    const DoorGeometry g = door_geometry(world, world.doors[i]);
    in.t = Eigen::Vector3d(g.hinge.x(), g.hinge.y(), 0.0);
    in.R = I.door_rotation(i);
    in.door_index = static_cast<int>(i);
    I.add_instance(std::move(in), true);
  }
  for (size_t i = 0; i < world.objects.size(); ++i) {
    const SceneObject& o = world.objects[i];
    Instance in;
    in.geoms.push_back(Geom{make_object_mesh(o), class_id(o.object_class), static_cast<int>(i) + 1});
    in.R = pose_rotation(o.pose);
    in.t = o.pose.position;
    in.object_index = static_cast<int>(i);
    I.add_static(transformed(in.geoms.front().mesh, in.R, in.t), in.geoms.front().class_id, static_cast<int>(i) + 1);
    I.add_instance(std::move(in), false);
  }
  rtcCommitScene(I.top);
}

Renderer::~Renderer() = default;

const World& Renderer::world() const
{
  return impl_->world;
}

size_t Renderer::triangle_count() const
{
  return impl_->triangles;
}

void Renderer::set_door_angle(size_t door_index, double angle)
{
  Impl& I = *impl_;
  if (door_index >= I.world.doors.size()) {
    throw std::out_of_range("Renderer::set_door_angle: door index " + std::to_string(door_index) + " >= " +
                            std::to_string(I.world.doors.size()));
  }
  if (!(angle >= 0.0 && angle <= M_PI / 2 + 1e-9)) {
    throw std::invalid_argument("Renderer::set_door_angle: angle must be in [0, pi/2], got " + std::to_string(angle));
  }
  I.world.doors[door_index].open_angle = angle;
  Instance& in = I.instances[I.door_instance[door_index]];
  in.R = I.door_rotation(door_index);
  set_transform(in.geometry, in.R, in.t);
  rtcCommitScene(I.top);
}

void Renderer::set_door_lever(size_t door_index, double lever_angle)
{
  Impl& I = *impl_;
  if (door_index >= I.world.doors.size()) {
    throw std::out_of_range("Renderer::set_door_lever: door index " + std::to_string(door_index) + " >= " +
                            std::to_string(I.world.doors.size()));
  }
  if (!(lever_angle >= 0.0 && lever_angle <= kMaxLeverAngle)) {
    throw std::invalid_argument("Renderer::set_door_lever: lever_angle must be in [0, " +
                                std::to_string(kMaxLeverAngle) + "] rad, got " + std::to_string(lever_angle));
  }
  I.world.doors[door_index].lever_angle = lever_angle;
  Instance& in = I.instances[I.door_instance[door_index]];
  Geom& handle = in.geoms[1];
  Mesh mesh = detail::door_handle_mesh(I.world, I.world.doors[door_index]);
  if (mesh.vertices.size() != handle.mesh.vertices.size()) {
    throw std::logic_error("Renderer::set_door_lever: handle topology changed");
  }
  // Geometry 1 of the door scene is the handle (geometry 0 the leaf); same topology, new vertices.
  RTCGeometry g = rtcGetGeometry(in.scene, 1);
  auto* v = static_cast<float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    v[3 * i] = mesh.vertices[i].x();
    v[3 * i + 1] = mesh.vertices[i].y();
    v[3 * i + 2] = mesh.vertices[i].z();
  }
  rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(g);
  rtcCommitScene(in.scene);
  handle.mesh = std::move(mesh);
  rtcCommitScene(I.top);
}

SurfaceHit Renderer::cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min,
                              double t_max) const
{
  const Impl& I = *impl_;
  SurfaceHit out;
  const double len = direction.norm();
  if (!(len > 0)) {
    throw std::invalid_argument("Renderer::cast_ray: zero direction");
  }
  const Eigen::Vector3d d = direction / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  init_ray(rh.ray, origin, d, static_cast<float>(t_min), static_cast<float>(t_max));
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(I.top, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
    return out;
  }
  const HitRecord hr = record(rh);
  const Impl::Resolved r = I.resolve(hr);
  out.hit = true;
  out.distance = rh.ray.tfar;
  out.point = origin + d * out.distance;
  Shade sh;
  I.surface(hr, r, d, out.normal, sh);
  out.material = r.geom->mesh.surfaces[r.geom->mesh.triangle_surface[hr.prim_id]].material;
  out.material.albedo = sh.albedo;
  out.instance = r.instance_id;
  out.class_id = r.geom->class_id;
  return out;
}

bool Renderer::occluded(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double epsilon) const
{
  const Eigen::Vector3d d = to - from;
  const double len = d.norm();
  if (len <= 2 * epsilon) {
    return false;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay ray;
  init_ray(ray, from, d / len, static_cast<float>(epsilon), static_cast<float>(len - epsilon));
  rtcOccluded1(impl_->top, &ctx, &ray);
  return ray.tfar < 0.0f;
}

RenderResult Renderer::render(const CameraIntrinsics& K, const Eigen::Isometry3d& T_world_camera,
                              const RenderOptions& options, GBuffer* gbuffer) const
{
  K.validate();
  options.effects.validate();
  const Impl& I = *impl_;
  const CameraEffects& fx = options.effects;
  const int W = K.width;
  const int H = K.height;
  RenderResult out;
  out.rgb.create(H, W, CV_8UC3);
  out.depth.create(H, W, CV_32FC1);
  out.instance.create(H, W, CV_32SC1);
  out.class_mask.create(H, W, CV_8UC1);
  if (gbuffer) {
    gbuffer->width = W;
    gbuffer->height = H;
    const size_t n = static_cast<size_t>(W) * H;
    gbuffer->point.assign(n, Eigen::Vector3f::Constant(kNaN));
    gbuffer->normal.assign(n, Eigen::Vector3f::Zero());
    gbuffer->laser_reflectance.assign(n, 0.0f);
    gbuffer->specular.assign(n, 0.0f);
  }
  const std::shared_ptr<const std::vector<Eigen::Vector3f>> ray_holder = I.rays(K);
  const std::vector<Eigen::Vector3f>& rays = *ray_holder;
  const Eigen::Matrix3d R_wc = T_world_camera.linear();
  const Eigen::Vector3d origin = T_world_camera.translation();
  const Eigen::Matrix3f R_cw_f = R_wc.transpose().cast<float>();

  std::vector<LightPrep> lights;
  for (const Light& l : I.world.lights) {
    LightPrep p;
    p.kind = l.kind == "point" ? 0 : 1;
    p.position = l.position;
    p.power = l.color * l.intensity;
    p.radius = l.radius;
    p.u = l.u;
    p.v = l.v;
    if (p.kind == 1) {
      p.normal = l.u.cross(l.v).normalized();
      p.area = 4.0 * l.u.cross(l.v).norm();
    }
    p.room = find_room(I.world.rooms, l.position.x(), l.position.y());
    lights.push_back(p);
  }
  const Eigen::Vector3d ambient = I.world.ambient.color * I.world.ambient.intensity;
  const ToneLut& tone = tone_lut();
  const double half_diag2 = 0.25 * (static_cast<double>(W) * W + static_cast<double>(H) * H);
  const uint64_t seed = hash64(fx.seed + 0x51ed2701ull);

  detail::parallel_for(H, I.threads, 4, [&](int64_t v0, int64_t v1) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    constexpr int kLanes = 8;
    struct Lane
    {
      bool hit = false;
      Eigen::Vector3d p, n, view, dir;
      Shade m;
      int room = -1;
      Eigen::Vector3d diffuse, spec;
      Eigen::Vector3d contrib, contrib_spec;
      uint64_t h = 0;
    };
    Lane lanes[kLanes];
    alignas(32) RTCRayHit8 prh;
    alignas(32) RTCRay8 srh;
    alignas(32) int valid[kLanes];
    for (int64_t v = v0; v < v1; ++v) {
      auto* rgb = out.rgb.ptr<uint8_t>(static_cast<int>(v));
      auto* depth = out.depth.ptr<float>(static_cast<int>(v));
      auto* inst = out.instance.ptr<int32_t>(static_cast<int>(v));
      auto* cls = out.class_mask.ptr<uint8_t>(static_cast<int>(v));
      for (int u0 = 0; u0 < W; u0 += kLanes) {
        // Primary rays: one packet of up to 8 pixels of this row.
        for (int k = 0; k < kLanes; ++k) {
          const int u = u0 + k;
          valid[k] = u < W ? -1 : 0;
          const Eigen::Vector3d d_cam =
            u < W ? Eigen::Vector3d(rays[static_cast<size_t>(v) * W + u].cast<double>()) : Eigen::Vector3d(0, 0, 1);
          const Eigen::Vector3d dir = R_wc * d_cam;
          lanes[k].dir = dir;
          prh.ray.org_x[k] = static_cast<float>(origin.x());
          prh.ray.org_y[k] = static_cast<float>(origin.y());
          prh.ray.org_z[k] = static_cast<float>(origin.z());
          prh.ray.dir_x[k] = static_cast<float>(dir.x());
          prh.ray.dir_y[k] = static_cast<float>(dir.y());
          prh.ray.dir_z[k] = static_cast<float>(dir.z());
          prh.ray.tnear[k] = 0.0f;
          prh.ray.tfar[k] = kInf;
          prh.ray.time[k] = 0.0f;
          prh.ray.mask[k] = 0xFFFFFFFFu;
          prh.ray.id[k] = static_cast<unsigned>(k);
          prh.ray.flags[k] = 0;
          prh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
          prh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect8(valid, I.top, &ctx, &prh);
        for (int k = 0; k < kLanes; ++k) {
          const int u = u0 + k;
          Lane& L = lanes[k];
          L.hit = false;
          if (u >= W) {
            continue;
          }
          const size_t pix = static_cast<size_t>(v) * W + u;
          if (prh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID) {
            depth[u] = kNaN;
            inst[u] = 0;
            cls[u] = kClassNone;
            continue;
          }
          const HitRecord hr = record(prh, k);
          const Impl::Resolved r = I.resolve(hr);
          const double t = prh.ray.tfar[k];
          depth[u] = static_cast<float>(t);  // d_cam.z == 1, so t is the optical-z depth
          inst[u] = r.instance_id;
          cls[u] = r.geom->class_id;
          L.hit = true;
          L.p = origin + L.dir * t;
          I.surface(hr, r, L.dir, L.n, L.m);
          if (gbuffer) {
            gbuffer->point[pix] = (rays[pix].cast<double>() * t).cast<float>();
            gbuffer->normal[pix] = R_cw_f * L.n.cast<float>();
            gbuffer->laser_reflectance[pix] = static_cast<float>(L.m.laser_reflectance);
            gbuffer->specular[pix] = static_cast<float>(L.m.specular);
          }
          L.view = -L.dir.normalized();
          L.room = find_room(I.world.rooms, L.p.x(), L.p.y());
          L.diffuse = ambient;
          L.spec = Eigen::Vector3d::Zero();
          L.h = hash64(seed ^ (pix * 0x9E3779B97F4A7C15ull));
        }
        // Direct light: for every light and sample, one shadow packet for the lanes it reaches.
        for (size_t li = 0; li < lights.size(); ++li) {
          const LightPrep& LP = lights[li];
          const int samples = (LP.kind == 1 || LP.radius > 0) && fx.shadows ? fx.light_samples : 1;
          for (int k = 0; k < kLanes; ++k) {
            lanes[k].contrib.setZero();
            lanes[k].contrib_spec.setZero();
          }
          for (int s = 0; s < samples; ++s) {
            bool any = false;
            Eigen::Vector3d e[kLanes];
            Eigen::Vector3d es[kLanes];
            for (int k = 0; k < kLanes; ++k) {
              Lane& L = lanes[k];
              valid[k] = 0;
              if (!L.hit || (LP.room >= 0 && L.room >= 0 && LP.room != L.room)) {
                continue;
              }
              // One sample: the light's centre (hard shadows, no sampling noise); more: stratified jitter.
              double a = 0.5;
              double b = 0.5;
              if (samples > 1) {
                L.h = hash64(L.h);
                a = (s + hash_uniform(L.h)) / samples;
                b = hash_uniform(hash64(L.h + 1));
              }
              Eigen::Vector3d lp;
              double weight = 1.0;
              if (LP.kind == 0) {
                lp = LP.position;
                if (LP.radius > 0 && fx.shadows && samples > 1) {
                  const double z = 2 * a - 1;
                  const double phi = 2 * M_PI * b;
                  const double rr = std::sqrt(std::max(0.0, 1 - z * z));
                  lp += LP.radius * Eigen::Vector3d(rr * std::cos(phi), rr * std::sin(phi), z) *
                        std::cbrt(hash_uniform(hash64(L.h + 2)));
                }
              } else {
                lp = LP.position + (2 * a - 1) * LP.u + (2 * b - 1) * LP.v;
              }
              Eigen::Vector3d ldir = lp - L.p;
              const double dist2 = ldir.squaredNorm();
              ldir /= std::sqrt(dist2);
              const double cos_s = L.n.dot(ldir);
              if (cos_s <= 0) {
                continue;
              }
              if (LP.kind == 1) {
                const double cos_l = -LP.normal.dot(ldir);
                if (cos_l <= 0) {
                  continue;
                }
                weight = cos_l * LP.area / M_PI;
              }
              const double irr = weight / dist2;
              e[k] = LP.power * (irr * cos_s);
              es[k].setZero();
              if (L.m.specular > 0) {
                // Highlight towards the light's centre (the sampled point only decides visibility),
                // so soft shadows do not turn highlights into sparkle noise.
                const Eigen::Vector3d lc = (LP.position - L.p).normalized();
                const double cos_c = L.n.dot(lc);
                const double rv = (2 * cos_c * L.n - lc).dot(L.view);
                if (rv > 0 && cos_c > 0) {
                  es[k] = LP.power * (irr * std::pow(rv, L.m.shininess) * (L.m.shininess + 2) / (2 * M_PI) * 0.25);
                }
              }
              valid[k] = -1;
              any = true;
              const Eigen::Vector3d p_off = L.p + L.n * 2e-4;
              const Eigen::Vector3d sd = lp - p_off;
              srh.org_x[k] = static_cast<float>(p_off.x());
              srh.org_y[k] = static_cast<float>(p_off.y());
              srh.org_z[k] = static_cast<float>(p_off.z());
              srh.dir_x[k] = static_cast<float>(sd.x());
              srh.dir_y[k] = static_cast<float>(sd.y());
              srh.dir_z[k] = static_cast<float>(sd.z());
              srh.tnear[k] = 0.0f;
              srh.tfar[k] = 0.999f;
              srh.time[k] = 0.0f;
              srh.mask[k] = 0xFFFFFFFFu;
              srh.id[k] = static_cast<unsigned>(k);
              srh.flags[k] = 0;
            }
            if (!any) {
              continue;
            }
            if (fx.shadows) {
              RTCIntersectContext sctx;
              rtcInitIntersectContext(&sctx);
              rtcOccluded8(valid, I.top, &sctx, &srh);
            }
            for (int k = 0; k < kLanes; ++k) {
              if (valid[k] && !(fx.shadows && srh.tfar[k] < 0.0f)) {
                lanes[k].contrib += e[k];
                lanes[k].contrib_spec += es[k];
              }
            }
          }
          for (int k = 0; k < kLanes; ++k) {
            lanes[k].diffuse += lanes[k].contrib / samples;
            lanes[k].spec += lanes[k].contrib_spec / samples;
          }
        }
        // Tone mapping, vignetting and sensor noise.
        for (int k = 0; k < kLanes && u0 + k < W; ++k) {
          const int u = u0 + k;
          const size_t pix = static_cast<size_t>(v) * W + u;
          const Lane& L = lanes[k];
          const Eigen::Vector3d color =
            L.hit ? Eigen::Vector3d(L.m.albedo.cwiseProduct(L.diffuse) * (1.0 - L.m.specular) + L.spec * L.m.specular)
                  : Eigen::Vector3d::Zero();
          const double du = u - K.cx;
          const double dv = v - K.cy;
          const double vig = 1.0 - fx.vignetting * (du * du + dv * dv) / half_diag2;
          const double gain = fx.exposure * vig;
          const uint64_t nh = hash64(seed + pix * 3 + 0x1234567ull);
          for (int c = 0; c < 3; ++c) {
            float val = tone(static_cast<float>(color[c] * gain));
            if (fx.noise_sigma > 0) {
              val += static_cast<float>(fx.noise_sigma) * detail::hash_gauss(hash64(nh + c));
            }
            rgb[3 * u + c] = static_cast<uint8_t>(std::clamp(val + 0.5f, 0.0f, 255.0f));
          }
        }
      }
    }
  });

  if (!options.boxes) {
    return out;
  }
  // Visible pixels and boxes per object.
  const size_t n_obj = I.world.objects.size();
  std::vector<int> count(n_obj + 1, 0);
  std::vector<cv::Rect> rects(n_obj + 1);
  std::vector<int> x0(n_obj + 1, W), y0(n_obj + 1, H), x1(n_obj + 1, -1), y1(n_obj + 1, -1);
  for (int v = 0; v < H; ++v) {
    const auto* inst = out.instance.ptr<int32_t>(v);
    for (int u = 0; u < W; ++u) {
      const int id = inst[u];
      if (id > 0) {
        ++count[id];
        x0[id] = std::min(x0[id], u);
        y0[id] = std::min(y0[id], v);
        x1[id] = std::max(x1[id], u);
        y1[id] = std::max(y1[id], v);
      }
    }
  }
  std::vector<int> visible_ids;
  for (size_t id = 1; id <= n_obj; ++id) {
    if (count[id] > 0) {
      visible_ids.push_back(static_cast<int>(id));
    }
  }
  std::vector<ObjectBox> boxes(visible_ids.size());
  std::vector<int> obj_instance(n_obj, -1);
  for (size_t i = 0; i < I.instances.size(); ++i) {
    if (I.instances[i].object_index >= 0) {
      obj_instance[I.instances[i].object_index] = static_cast<int>(i);
    }
  }
  const Eigen::Isometry3d T_cw = T_world_camera.inverse();
  detail::parallel_for(static_cast<int64_t>(visible_ids.size()), I.threads, 1, [&](int64_t b0, int64_t b1) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int64_t bi = b0; bi < b1; ++bi) {
      const int id = visible_ids[bi];
      const Instance& in = I.instances[obj_instance[id - 1]];
      ObjectBox& box = boxes[bi];
      box.instance = id;
      box.object_id = I.world.objects[id - 1].id;
      box.class_id = in.geoms.front().class_id;
      box.box = cv::Rect(x0[id], y0[id], x1[id] - x0[id] + 1, y1[id] - y0[id] + 1);
      box.visible_pixels = count[id];
      // Image region the object can cover: its projected bounds (padded for distortion) and the visible box.
      int rx0 = x0[id], ry0 = y0[id], rx1 = x1[id], ry1 = y1[id];
      bool behind = false;
      double px0 = 1e18, py0 = 1e18, px1 = -1e18, py1 = -1e18;
      for (int c = 0; c < 8; ++c) {
        const Eigen::Vector3d corner((c & 1) ? in.hi.x() : in.lo.x(), (c & 2) ? in.hi.y() : in.lo.y(),
                                     (c & 4) ? in.hi.z() : in.lo.z());
        const Eigen::Vector3d pc = T_cw * (in.R * corner + in.t);
        if (pc.z() < 1e-3) {
          behind = true;
          break;
        }
        const Eigen::Vector2d px = K.project(pc);
        px0 = std::min(px0, px.x());
        py0 = std::min(py0, px.y());
        px1 = std::max(px1, px.x());
        py1 = std::max(py1, px.y());
      }
      if (behind) {
        rx0 = 0;
        ry0 = 0;
        rx1 = W - 1;
        ry1 = H - 1;
        box.truncated = true;
      } else {
        const double pad = 3.0 + 0.05 * std::max(px1 - px0, py1 - py0);
        box.truncated = px0 - pad < 0 || py0 - pad < 0 || px1 + pad > W - 1 || py1 + pad > H - 1;
        rx0 = std::min(rx0, static_cast<int>(std::max(0.0, std::floor(px0 - pad))));
        ry0 = std::min(ry0, static_cast<int>(std::max(0.0, std::floor(py0 - pad))));
        rx1 = std::max(rx1, static_cast<int>(std::min<double>(W - 1, std::ceil(px1 + pad))));
        ry1 = std::max(ry1, static_cast<int>(std::min<double>(H - 1, std::ceil(py1 + pad))));
      }
      const Eigen::Matrix3d R_lw = in.R.transpose();
      const Eigen::Vector3d o_local = R_lw * (origin - in.t);
      int alone = 0;
      for (int v = ry0; v <= ry1; ++v) {
        for (int u = rx0; u <= rx1; ++u) {
          const Eigen::Vector3d d_local = R_lw * (R_wc * rays[static_cast<size_t>(v) * W + u].cast<double>());
          RTCRay ray;
          init_ray(ray, o_local, d_local, 0.0f, kInf);
          rtcOccluded1(in.scene, &ctx, &ray);
          alone += ray.tfar < 0.0f ? 1 : 0;
        }
      }
      box.unoccluded_pixels = std::max(alone, box.visible_pixels);
      box.visible_fraction = static_cast<double>(box.visible_pixels) / box.unoccluded_pixels;
      box.occluded_fraction = 1.0 - box.visible_fraction;
    }
  });
  out.boxes = std::move(boxes);
  return out;
}

}  // namespace mantis_sim
