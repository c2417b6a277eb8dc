#include "mantis_fusion/normals.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace mantis_fusion {

void NormalParams::validate() const {
  if (window_radius < 1) throw std::invalid_argument("NormalParams.window_radius must be >= 1");
  if (min_valid_points < 3) throw std::invalid_argument("NormalParams.min_valid_points must be >= 3");
  if (!(max_relative_depth_jump > 0.0)) throw std::invalid_argument("NormalParams.max_relative_depth_jump must be > 0");
}

NormalMap compute_normals(const cv::Mat& points, const NormalParams& params) {
  params.validate();
  if (points.empty() || points.type() != CV_32FC3) {
    throw std::invalid_argument("compute_normals: points must be a non-empty CV_32FC3 organised cloud");
  }
  const int w = points.cols, h = points.rows;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Centre coordinates on a reference point to keep the second moments well conditioned.
  cv::Vec3d ref(0, 0, 0);
  {
    long n = 0;
    for (int y = 0; y < h; y += 8) {
      for (int x = 0; x < w; x += 8) {
        const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
        if (std::isfinite(p[2])) {
          ref += cv::Vec3d(p[0], p[1], p[2]);
          ++n;
        }
      }
    }
    if (n > 0) ref /= static_cast<double>(n);
  }
  // Integral image of 10 channels: count, x, y, z, xx, xy, xz, yy, yz, zz.
  constexpr int kC = 10;
  const int iw = w + 1;
  std::vector<double> integral(static_cast<size_t>(iw) * (h + 1) * kC, 0.0);
  for (int y = 0; y < h; ++y) {
    const auto* prow = points.ptr<cv::Vec3f>(y);
    double row[kC] = {0};
    double* out = &integral[(static_cast<size_t>(y + 1) * iw + 1) * kC];
    const double* above = &integral[(static_cast<size_t>(y) * iw + 1) * kC];
    for (int x = 0; x < w; ++x) {
      const cv::Vec3f& p = prow[x];
      if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) {
        const double px = p[0] - ref[0], py = p[1] - ref[1], pz = p[2] - ref[2];
        row[0] += 1.0;
        row[1] += px;
        row[2] += py;
        row[3] += pz;
        row[4] += px * px;
        row[5] += px * py;
        row[6] += px * pz;
        row[7] += py * py;
        row[8] += py * pz;
        row[9] += pz * pz;
      }
      for (int c = 0; c < kC; ++c) out[x * kC + c] = above[x * kC + c] + row[c];
    }
  }
  NormalMap result;
  result.normals.create(h, w, CV_32FC3);
  result.curvature.create(h, w, CV_32FC1);
  const int r = params.window_radius;
  const float jump = static_cast<float>(params.max_relative_depth_jump);
#pragma omp parallel for schedule(static)
  for (int y = 0; y < h; ++y) {
    const auto* prow = points.ptr<cv::Vec3f>(y);
    auto* nrow = result.normals.ptr<cv::Vec3f>(y);
    auto* crow = result.curvature.ptr<float>(y);
    const int y0 = std::max(0, y - r), y1 = std::min(h, y + r + 1);
    for (int x = 0; x < w; ++x) {
      nrow[x] = cv::Vec3f(nan, nan, nan);
      crow[x] = nan;
      const cv::Vec3f& p = prow[x];
      if (!std::isfinite(p[2])) continue;
      // Depth-discontinuity check against the 4-neighbours.
      bool edge = false;
      const float lim = jump * std::abs(p[2]);
      if (x > 0 && std::abs(prow[x - 1][2] - p[2]) > lim) edge = true;
      if (x + 1 < w && std::abs(prow[x + 1][2] - p[2]) > lim) edge = true;
      if (y > 0 && std::abs(points.ptr<cv::Vec3f>(y - 1)[x][2] - p[2]) > lim) edge = true;
      if (y + 1 < h && std::abs(points.ptr<cv::Vec3f>(y + 1)[x][2] - p[2]) > lim) edge = true;
      if (edge) continue;  // NaN neighbours compare false and do not count as an edge
      const int x0 = std::max(0, x - r), x1 = std::min(w, x + r + 1);
      const double* i11 = &integral[(static_cast<size_t>(y1) * iw + x1) * kC];
      const double* i01 = &integral[(static_cast<size_t>(y0) * iw + x1) * kC];
      const double* i10 = &integral[(static_cast<size_t>(y1) * iw + x0) * kC];
      const double* i00 = &integral[(static_cast<size_t>(y0) * iw + x0) * kC];
      double s[kC];
      for (int k = 0; k < kC; ++k) s[k] = i11[k] - i01[k] - i10[k] + i00[k];
      const double n = s[0];
      if (n < params.min_valid_points) continue;
      const double mx = s[1] / n, my = s[2] / n, mz = s[3] / n;
      // Covariance [[a b c] [b d e] [c e f]] (moments accumulated in double against cancellation).
      const double a = s[4] / n - mx * mx, b = s[5] / n - mx * my, c = s[6] / n - mx * mz;
      const double dd = s[7] / n - my * my, e = s[8] / n - my * mz, f = s[9] / n - mz * mz;
      const double trace = a + dd + f;
      if (!(trace > 0.0)) continue;
      // Closed form instead of a 3x3 eigen-solve (3x faster, exact in the limit of a thin patch):
      // the smallest-eigenvalue eigenvector is orthogonal to the span of the covariance's columns,
      // so it is the largest of the three pairwise column cross products; the smallest eigenvalue
      // is det / (sum of principal 2x2 minors) to first order in lambda_min / lambda_mid.
      const Eigen::Vector3d c0(a, b, c), c1(b, dd, e), c2(c, e, f);
      Eigen::Vector3d nv = c0.cross(c1);
      Eigen::Vector3d alt = c0.cross(c2);
      if (alt.squaredNorm() > nv.squaredNorm()) nv = alt;
      alt = c1.cross(c2);
      if (alt.squaredNorm() > nv.squaredNorm()) nv = alt;
      const double len = nv.norm();
      if (!(len > 0.0)) continue;
      nv /= len;
      if (nv.dot(Eigen::Vector3d(p[0], p[1], p[2])) > 0.0) nv = -nv;
      const double minors = (a * dd - b * b) + (a * f - c * c) + (dd * f - e * e);
      const double det = c0.dot(c1.cross(c2));
      const double lambda_min = minors > 0.0 ? std::max(0.0, det / minors) : 0.0;
      nrow[x] = cv::Vec3f(static_cast<float>(nv.x()), static_cast<float>(nv.y()), static_cast<float>(nv.z()));
      crow[x] = static_cast<float>(std::min(lambda_min / trace, 1.0 / 3.0));
    }
  }
  return result;
}

}  // namespace mantis_fusion
