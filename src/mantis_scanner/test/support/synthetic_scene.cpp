#include "synthetic_scene.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace mantis_scanner::synthetic
{

void Scene::add_rectangle(const Eigen::Vector3d & c, const Eigen::Vector3d & u, const Eigen::Vector3d & v,
  double hu, double hv, double albedo)
{
  Primitive p;
  p.kind = Primitive::Kind::kRectangle;
  p.centre = c;
  p.axis_u = u.normalized();
  p.axis_v = v.normalized();
  p.half_extent = Eigen::Vector3d(hu, hv, 0.0);
  p.albedo = albedo;
  prims_.push_back(p);
}

void Scene::add_box(const Eigen::Vector3d & c, const Eigen::Vector3d & h, double albedo)
{
  Primitive p;
  p.kind = Primitive::Kind::kBox;
  p.centre = c;
  p.half_extent = h;
  p.albedo = albedo;
  prims_.push_back(p);
}

void Scene::add_cylinder(const Eigen::Vector3d & c, double radius, double height, double albedo)
{
  Primitive p;
  p.kind = Primitive::Kind::kCylinder;
  p.centre = c;
  p.half_extent = Eigen::Vector3d(radius, 0.5 * height, 0.0);
  p.albedo = albedo;
  prims_.push_back(p);
}

namespace
{
bool hit_rectangle(const Primitive & p, const Eigen::Vector3d & o, const Eigen::Vector3d & d, double & t)
{
  const Eigen::Vector3d n = p.axis_u.cross(p.axis_v);
  const double den = n.dot(d);
  if (std::abs(den) < 1e-12) {
    return false;
  }
  t = n.dot(p.centre - o) / den;
  const Eigen::Vector3d q = o + t * d - p.centre;
  return std::abs(q.dot(p.axis_u)) <= p.half_extent.x() && std::abs(q.dot(p.axis_v)) <= p.half_extent.y();
}

bool hit_box(const Primitive & p, const Eigen::Vector3d & o, const Eigen::Vector3d & d, double t_min,
  double & t)
{
  double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double lo = p.centre[i] - p.half_extent[i], hi = p.centre[i] + p.half_extent[i];
    if (std::abs(d[i]) < 1e-15) {
      if (o[i] < lo || o[i] > hi) {
        return false;
      }
      continue;
    }
    double a = (lo - o[i]) / d[i], b = (hi - o[i]) / d[i];
    if (a > b) {std::swap(a, b);}
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) {
    return false;
  }
  t = t0 > t_min ? t0 : t1;
  return true;
}

bool hit_cylinder(const Primitive & p, const Eigen::Vector3d & o, const Eigen::Vector3d & d, double t_min,
  double & t)
{
  // Axis along y through centre.
  const double r = p.half_extent.x(), h = p.half_extent.y();
  const double ox = o.x() - p.centre.x(), oz = o.z() - p.centre.z();
  const double a = d.x() * d.x() + d.z() * d.z();
  double best = std::numeric_limits<double>::infinity();
  if (a > 1e-15) {
    const double b = 2.0 * (ox * d.x() + oz * d.z());
    const double c = ox * ox + oz * oz - r * r;
    const double disc = b * b - 4 * a * c;
    if (disc >= 0.0) {
      const double s = std::sqrt(disc);
      for (double tc : {(-b - s) / (2 * a), (-b + s) / (2 * a)}) {
        const double y = o.y() + tc * d.y() - p.centre.y();
        if (tc > t_min && std::abs(y) <= h && tc < best) {
          best = tc;
        }
      }
    }
  }
  if (std::abs(d.y()) > 1e-15) {
    for (double yc : {p.centre.y() - h, p.centre.y() + h}) {
      const double tc = (yc - o.y()) / d.y();
      const double x = o.x() + tc * d.x() - p.centre.x(), z = o.z() + tc * d.z() - p.centre.z();
      if (tc > t_min && x * x + z * z <= r * r && tc < best) {
        best = tc;
      }
    }
  }
  if (!std::isfinite(best)) {
    return false;
  }
  t = best;
  return true;
}
}  // namespace

int Scene::intersect(const Eigen::Vector3d & o, const Eigen::Vector3d & d, double t_min, double t_max,
  double & t) const
{
  int best = -1;
  double bt = t_max;
  for (size_t i = 0; i < prims_.size(); ++i) {
    double tc = 0.0;
    bool ok = false;
    switch (prims_[i].kind) {
      case Primitive::Kind::kRectangle: ok = hit_rectangle(prims_[i], o, d, tc); break;
      case Primitive::Kind::kBox: ok = hit_box(prims_[i], o, d, t_min, tc); break;
      case Primitive::Kind::kCylinder: ok = hit_cylinder(prims_[i], o, d, t_min, tc); break;
    }
    if (ok && tc > t_min && tc < bt) {
      bt = tc;
      best = static_cast<int>(i);
    }
  }
  t = bt;
  return best;
}

Renderer::Renderer(const CameraInfo & camera, const Scene & scene, const Eigen::Vector3d & origin,
  const RenderOptions & options)
: camera_(camera), scene_(scene), origin_(origin), opt_(options)
{
  const int w = camera.width, h = camera.height;
  depth_.create(h, w, CV_32FC1);
  ids_.create(h, w, CV_32SC1);
  points_.create(h, w, CV_32FC3);
  lit_.create(h, w, CV_8UC1);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const Eigen::Vector3d d((u - camera.cx()) / camera.fx(), (v - camera.cy()) / camera.fy(), 1.0);
      double t = 0.0;
      const int id = scene_.intersect(Eigen::Vector3d::Zero(), d, 1e-6, 1e9, t);
      ids_.at<int>(v, u) = id;
      if (id < 0) {
        depth_.at<float>(v, u) = std::numeric_limits<float>::quiet_NaN();
        lit_.at<std::uint8_t>(v, u) = 0;
        continue;
      }
      const Eigen::Vector3d X = t * d;
      depth_.at<float>(v, u) = static_cast<float>(X.z());
      points_.at<cv::Vec3f>(v, u) = cv::Vec3f(static_cast<float>(X.x()), static_cast<float>(X.y()),
          static_cast<float>(X.z()));
      const Eigen::Vector3d toX = X - origin_;
      const double dist = toX.norm();
      double tl = 0.0;
      const int idl = scene_.intersect(origin_, toX / dist, 1e-6, dist * (1.0 - 1e-6), tl);
      lit_.at<std::uint8_t>(v, u) = (idl < 0 || tl >= dist * (1.0 - 1e-5)) ? 1 : 0;
    }
  }
}

bool Renderer::lit(int u, int v) const
{
  return lit_.at<std::uint8_t>(v, u) != 0;
}

cv::Mat Renderer::render(const Plane & laser, int frame_index) const
{
  const int w = camera_.width, h = camera_.height;
  cv::Mat noise(h, w, CV_32FC1);
  cv::RNG rng(opt_.seed * 1000003ULL + static_cast<std::uint64_t>(frame_index));
  rng.fill(noise, cv::RNG::NORMAL, 0.0, opt_.noise_sigma);
  cv::Mat img(h, w, opt_.color ? CV_8UC3 : CV_8UC1);
  const double inv2s2 = 1.0 / (2.0 * opt_.sheet_sigma_m * opt_.sheet_sigma_m);
  const double cutoff = 5.0 * opt_.sheet_sigma_m;
  const auto & prims = scene_.primitives();
  for (int v = 0; v < h; ++v) {
    const int * id = ids_.ptr<int>(v);
    const cv::Vec3f * P = points_.ptr<cv::Vec3f>(v);
    const float * nz = noise.ptr<float>(v);
    std::uint8_t * out = img.ptr<std::uint8_t>(v);
    for (int u = 0; u < w; ++u) {
      double amb = 0.0, las = 0.0;
      if (id[u] >= 0) {
        const double albedo = prims[static_cast<size_t>(id[u])].albedo;
        amb = opt_.ambient * albedo;
        const double dist = laser.normal.x() * P[u][0] + laser.normal.y() * P[u][1] +
          laser.normal.z() * P[u][2] + laser.d;
        if (std::abs(dist) < cutoff && lit_.at<std::uint8_t>(v, u)) {
          las = opt_.laser_amplitude * albedo * std::exp(-dist * dist * inv2s2);
        }
      }
      auto sat = [](double x) {
          return static_cast<std::uint8_t>(std::clamp(std::lround(x), 0L, 255L));
        };
      if (opt_.color) {
        out[3 * u + 0] = sat(amb + 0.15 * las + nz[u]);
        out[3 * u + 1] = sat(amb + las + nz[u]);
        out[3 * u + 2] = sat(amb + 0.15 * las + nz[u]);
      } else {
        out[u] = sat(amb + las + nz[u]);
      }
    }
  }
  return img;
}

std::vector<float> Renderer::true_columns(const Plane & laser) const
{
  const int w = camera_.width, h = camera_.height;
  std::vector<float> cols(static_cast<size_t>(h), std::numeric_limits<float>::quiet_NaN());
  for (int v = 0; v < h; ++v) {
    const int * id = ids_.ptr<int>(v);
    const cv::Vec3f * P = points_.ptr<cv::Vec3f>(v);
    auto sd = [&](int u) {
        return laser.normal.x() * P[u][0] + laser.normal.y() * P[u][1] + laser.normal.z() * P[u][2] + laser.d;
      };
    for (int u = 0; u + 1 < w; ++u) {
      if (id[u] < 0 || id[u] != id[u + 1]) {
        continue;
      }
      const double a = sd(u), b = sd(u + 1);
      if ((a <= 0.0 && b > 0.0) || (a >= 0.0 && b < 0.0)) {
        // Same surface, no depth jump (box edges / silhouettes excluded).
        if (std::abs(P[u][2] - P[u + 1][2]) > 0.01f) {
          continue;
        }
        const float c = static_cast<float>(u + a / (a - b));
        const int un = static_cast<int>(std::lround(c));
        if (lit(un, v)) {
          cols[static_cast<size_t>(v)] = c;
          break;
        }
      }
    }
  }
  return cols;
}

StageModel vertical_sweep_stage(const Eigen::Vector3d & origin)
{
  StageModel m;
  m.axis_point = origin;
  m.axis_direction = Eigen::Vector3d::UnitY();
  // Plane at angle 0: x = origin.x (contains the y axis and the z direction).
  m.base_plane.normal = Eigen::Vector3d::UnitX();
  m.base_plane.d = -origin.x();
  m.rotating = true;
  m.encoder_scale_rad_per_tick = M_PI / 180.0 / 100.0;  // 0.01 degree per tick
  return m;
}

}  // namespace mantis_scanner::synthetic
