// Internal: helpers that append primitives to a Mesh.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "mantis_sim/objects.hpp"

namespace mantis_sim::detail
{

class MeshBuilder
{
public:
  explicit MeshBuilder(Mesh& mesh) : m_(mesh) {}

  uint16_t add_surface(const Material& material, int texture = -1);
  int add_texture(Texture texture);

  /// Box with centre `c`, half extents `h`, rotation `R`. Each face gets UVs in [0,1].
  void add_box(const Eigen::Vector3d& c, const Eigen::Vector3d& h, const Eigen::Matrix3d& R, uint16_t surface);
  /// Axis-aligned box from min to max corner.
  void add_aabb(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, uint16_t surface)
  {
    add_box((lo + hi) / 2.0, (hi - lo) / 2.0, Eigen::Matrix3d::Identity(), surface);
  }

  struct ProfilePoint
  {
    double r;
    double z;
  };
  /// Surface of revolution about +z: the polyline (r, z) revolved with `segments`
  /// steps; segment i (points i..i+1) uses surfaces[i]. UV: u = angle / 2pi,
  /// v = (z - v_z0) / (v_z1 - v_z0). Smooth normals around the axis.
  void add_lathe(const std::vector<ProfilePoint>& profile, const std::vector<uint16_t>& surfaces, int segments,
                 double v_z0, double v_z1);

  /// Tube of circular cross-section `radius` along a polyline (no caps).
  void add_tube(const std::vector<Eigen::Vector3d>& path, double radius, int sides, uint16_t surface);

  /// Flat quad with corners c + (±a) + (±b); normal a x b; UV u along a, v along b.
  void add_quad(const Eigen::Vector3d& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b, uint16_t surface);

  void append(const Mesh& other, const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

private:
  uint32_t vertex(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector2d& uv);
  void tri(uint32_t a, uint32_t b, uint32_t c, uint16_t s);
  Mesh& m_;
};

}  // namespace mantis_sim::detail
