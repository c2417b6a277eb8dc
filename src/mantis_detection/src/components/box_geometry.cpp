// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_detection/components/box_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace mantis::detection
{

void BoxGeometryParams::validate() const
{
  if (!(depth_band_m > 0.0)) {
    throw std::invalid_argument("BoxGeometryParams: depth_band_m must be > 0, got " +
            std::to_string(depth_band_m));
  }
  if (!(trim >= 0.0 && trim < 0.5)) {
    throw std::invalid_argument("BoxGeometryParams: trim must be in [0, 0.5), got " + std::to_string(trim));
  }
  if (min_points < 1) {throw std::invalid_argument("BoxGeometryParams: min_points must be >= 1");}
}

namespace
{

double quantile(std::vector<double> & v, double q)
{
  const auto k = static_cast<std::ptrdiff_t>(std::llround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

}  // namespace

std::optional<BoxGeometry> box_geometry(const cv::Mat & depth, const Box & box,
  const CameraIntrinsics & K, const BoxGeometryParams & params)
{
  params.validate();
  if (depth.type() != CV_32FC1) {
    throw std::invalid_argument("box_geometry: depth must be CV_32FC1");
  }
  if (!(K.fx > 0.0 && K.fy > 0.0)) {throw std::invalid_argument("box_geometry: focal lengths must be > 0");}
  const int x0 = std::max(0, static_cast<int>(std::floor(box.x)));
  const int y0 = std::max(0, static_cast<int>(std::floor(box.y)));
  const int x1 = std::min(depth.cols, static_cast<int>(std::ceil(box.x + box.w)));
  const int y1 = std::min(depth.rows, static_cast<int>(std::ceil(box.y + box.h)));
  std::vector<double> zs;
  for (int v = y0; v < y1; ++v) {
    const float * row = depth.ptr<float>(v);
    for (int u = x0; u < x1; ++u) {
      if (std::isfinite(row[u]) && row[u] > 0.0f) {zs.push_back(row[u]);}
    }
  }
  if (static_cast<int>(zs.size()) < params.min_points) {return std::nullopt;}
  std::vector<double> tmp = zs;
  const double median = quantile(tmp, 0.5);
  std::vector<double> xs, ys;
  zs.clear();
  for (int v = y0; v < y1; ++v) {
    const float * row = depth.ptr<float>(v);
    for (int u = x0; u < x1; ++u) {
      const double z = row[u];
      if (!(std::isfinite(z) && z > 0.0) || std::abs(z - median) > params.depth_band_m) {continue;}
      xs.push_back((u - K.cx) * z / K.fx);
      ys.push_back((v - K.cy) * z / K.fy);
      zs.push_back(z);
    }
  }
  if (static_cast<int>(zs.size()) < params.min_points) {return std::nullopt;}
  BoxGeometry g;
  g.points = static_cast<int>(zs.size());
  std::vector<double> * axes[3] = {&xs, &ys, &zs};
  for (int a = 0; a < 3; ++a) {
    const double lo = quantile(*axes[a], params.trim);
    const double hi = quantile(*axes[a], 1.0 - params.trim);
    g.center[a] = 0.5 * (lo + hi);
    g.size[a] = hi - lo;
  }
  return g;
}

}  // namespace mantis::detection
