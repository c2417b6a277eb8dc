#include "mesh_builder.hpp"

#include <cmath>

namespace mantis_sim::detail
{

uint16_t MeshBuilder::add_surface(const Material& material, int texture)
{
  m_.surfaces.push_back(Surface{material, texture});
  return static_cast<uint16_t>(m_.surfaces.size() - 1);
}

int MeshBuilder::add_texture(Texture texture)
{
  m_.textures.push_back(std::move(texture));
  return static_cast<int>(m_.textures.size() - 1);
}

uint32_t MeshBuilder::vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector2d& uv)
{
  m_.vertices.push_back(p.cast<float>());
  m_.normals.push_back(n.normalized().cast<float>());
  m_.uvs.push_back(uv.cast<float>());
  return static_cast<uint32_t>(m_.vertices.size() - 1);
}

void MeshBuilder::tri(uint32_t a, uint32_t b, uint32_t c, uint16_t s)
{
  m_.triangles.push_back({a, b, c});
  m_.triangle_surface.push_back(s);
}

void MeshBuilder::add_quad(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                           uint16_t surface)
{
  const Eigen::Vector3d n = a.cross(b);
  const uint32_t v0 = vertex(c - a - b, n, {0, 0});
  const uint32_t v1 = vertex(c + a - b, n, {1, 0});
  const uint32_t v2 = vertex(c + a + b, n, {1, 1});
  const uint32_t v3 = vertex(c - a + b, n, {0, 1});
  tri(v0, v1, v2, surface);
  tri(v0, v2, v3, surface);
}

void MeshBuilder::add_box(const Eigen::Vector3d& c, const Eigen::Vector3d& h, const Eigen::Matrix3d& R,
                          uint16_t surface)
{
  const Eigen::Vector3d ex = R.col(0) * h.x();
  const Eigen::Vector3d ey = R.col(1) * h.y();
  const Eigen::Vector3d ez = R.col(2) * h.z();
  add_quad(c + ex, ey, ez, surface);
  add_quad(c - ex, ez, ey, surface);
  add_quad(c + ey, ez, ex, surface);
  add_quad(c - ey, ex, ez, surface);
  add_quad(c + ez, ex, ey, surface);
  add_quad(c - ez, ey, ex, surface);
}

void MeshBuilder::add_lathe(const std::vector<ProfilePoint>& profile, const std::vector<uint16_t>& surfaces,
                            int segments, double v_z0, double v_z1)
{
  const double vz = std::abs(v_z1 - v_z0) > 1e-9 ? v_z1 - v_z0 : 1.0;
  for (size_t i = 0; i + 1 < profile.size(); ++i) {
    const ProfilePoint p0 = profile[i];
    const ProfilePoint p1 = profile[i + 1];
    const double dr = p1.r - p0.r;
    const double dz = p1.z - p0.z;
    const double len = std::hypot(dr, dz);
    if (len < 1e-9) {
      continue;
    }
    const double nr = dz / len;
    const double nz = -dr / len;
    const uint32_t base = static_cast<uint32_t>(m_.vertices.size());
    for (int s = 0; s <= segments; ++s) {
      const double a = 2.0 * M_PI * s / segments;
      const double ca = std::cos(a);
      const double sa = std::sin(a);
      const Eigen::Vector3d n(nr * ca, nr * sa, nz);
      const double u = static_cast<double>(s) / segments;
      vertex({p0.r * ca, p0.r * sa, p0.z}, n, {u, (p0.z - v_z0) / vz});
      vertex({p1.r * ca, p1.r * sa, p1.z}, n, {u, (p1.z - v_z0) / vz});
    }
    for (int s = 0; s < segments; ++s) {
      const uint32_t a0 = base + 2 * s;
      const uint32_t a1 = a0 + 1;
      const uint32_t b0 = a0 + 2;
      const uint32_t b1 = a0 + 3;
      // Skip degenerate triangles at the axis.
      if (p0.r > 1e-9) {
        tri(a0, b0, b1, surfaces[i]);
      }
      if (p1.r > 1e-9) {
        tri(a0, b1, a1, surfaces[i]);
      }
    }
  }
}

void MeshBuilder::add_tube(const std::vector<Eigen::Vector3d>& path, double radius, int sides, uint16_t surface)
{
  if (path.size() < 2) {
    return;
  }
  const uint32_t base = static_cast<uint32_t>(m_.vertices.size());
  for (size_t i = 0; i < path.size(); ++i) {
    const Eigen::Vector3d t =
      (path[std::min(i + 1, path.size() - 1)] - path[i == 0 ? 0 : i - 1]).normalized();
    Eigen::Vector3d ref = std::abs(t.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d a = t.cross(ref).normalized();
    const Eigen::Vector3d b = t.cross(a);
    for (int s = 0; s <= sides; ++s) {
      const double ang = 2.0 * M_PI * s / sides;
      const Eigen::Vector3d n = a * std::cos(ang) + b * std::sin(ang);
      vertex(path[i] + radius * n, n, {static_cast<double>(s) / sides, static_cast<double>(i) / (path.size() - 1)});
    }
  }
  const uint32_t ring = static_cast<uint32_t>(sides + 1);
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    for (int s = 0; s < sides; ++s) {
      const uint32_t a0 = base + static_cast<uint32_t>(i) * ring + s;
      const uint32_t a1 = a0 + 1;
      const uint32_t b0 = a0 + ring;
      const uint32_t b1 = b0 + 1;
      tri(a0, b0, b1, surface);
      tri(a0, b1, a1, surface);
    }
  }
}

void MeshBuilder::append(const Mesh& other, const Eigen::Matrix3d& R, const Eigen::Vector3d& t)
{
  const uint32_t vbase = static_cast<uint32_t>(m_.vertices.size());
  const uint16_t sbase = static_cast<uint16_t>(m_.surfaces.size());
  const int tbase = static_cast<int>(m_.textures.size());
  const Eigen::Matrix3f Rf = R.cast<float>();
  const Eigen::Vector3f tf = t.cast<float>();
  for (size_t i = 0; i < other.vertices.size(); ++i) {
    m_.vertices.push_back(Rf * other.vertices[i] + tf);
    m_.normals.push_back(other.normals.empty() ? Eigen::Vector3f::UnitZ() : Eigen::Vector3f(Rf * other.normals[i]));
    m_.uvs.push_back(other.uvs.empty() ? Eigen::Vector2f::Zero() : other.uvs[i]);
  }
  for (const Texture& tx : other.textures) {
    m_.textures.push_back(tx);
  }
  for (Surface s : other.surfaces) {
    if (s.texture >= 0) {
      s.texture += tbase;
    }
    m_.surfaces.push_back(s);
  }
  for (size_t i = 0; i < other.triangles.size(); ++i) {
    const auto& tr = other.triangles[i];
    tri(tr[0] + vbase, tr[1] + vbase, tr[2] + vbase, static_cast<uint16_t>(other.triangle_surface[i] + sbase));
  }
}

}  // namespace mantis_sim::detail
