#include "mantis_fusion/planes.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include <Eigen/Eigenvalues>

namespace mantis_fusion {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

/// First and second moments of a point set, mergeable.
struct Moments {
  double n = 0.0;
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ss = Eigen::Matrix3d::Zero();
  void add(const cv::Vec3f& p) {
    const Eigen::Vector3d v(p[0], p[1], p[2]);
    n += 1.0;
    s += v;
    ss += v * v.transpose();
  }
  void merge(const Moments& o) {
    n += o.n;
    s += o.s;
    ss += o.ss;
  }
  Eigen::Vector3d mean() const { return s / n; }
  Eigen::Matrix3d covariance() const {
    const Eigen::Vector3d m = mean();
    return ss / n - m * m.transpose();
  }
};

struct Region {
  Moments moments;
  Eigen::Vector3f normal = Eigen::Vector3f::Zero();
  float d = 0.0f;
  float rms = 0.0f;
  int parent = -1;  // union-find for coplanar merging
};

void fit(Region& r) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(r.moments.covariance());
  Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  const Eigen::Vector3d c = r.moments.mean();
  if (n.dot(c) > 0.0) n = -n;  // toward the camera at the origin
  r.normal = n.cast<float>();
  r.d = static_cast<float>(-n.dot(c));
  r.rms = static_cast<float>(std::sqrt(std::max(0.0, es.eigenvalues()(0))));
}

int find_root(std::vector<Region>& regions, int i) {
  while (regions[i].parent >= 0) i = regions[i].parent;
  return i;
}

inline bool finite3(const cv::Vec3f& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

}  // namespace

void PlaneParams::validate() const {
  auto angle = [](double v, const char* name) {
    if (!(v > 0.0 && v < 90.0)) throw std::invalid_argument(std::string("PlaneParams.") + name + " must be in (0, 90) degrees");
  };
  angle(max_normal_angle_deg, "max_normal_angle_deg");
  angle(merge_angle_deg, "merge_angle_deg");
  angle(inlier_normal_angle_deg, "inlier_normal_angle_deg");
  auto positive = [](double v, const char* name) {
    if (!(v > 0.0 && std::isfinite(v))) throw std::invalid_argument(std::string("PlaneParams.") + name + " must be positive");
  };
  positive(max_seed_curvature, "max_seed_curvature");
  positive(max_relative_neighbour_distance, "max_relative_neighbour_distance");
  positive(max_rms_residual, "max_rms_residual");
  positive(merge_distance, "merge_distance");
  positive(inlier_distance, "inlier_distance");
  if (min_region_points < 3) throw std::invalid_argument("PlaneParams.min_region_points must be >= 3");
}

void SupportParams::validate() const {
  if (!(up.norm() > 0.0f) || !up.allFinite()) throw std::invalid_argument("SupportParams.up must be a non-zero vector");
  if (!(horizontal_tolerance_deg > 0.0 && horizontal_tolerance_deg < 90.0)) {
    throw std::invalid_argument("SupportParams.horizontal_tolerance_deg must be in (0, 90)");
  }
  if (!(min_floor_area >= 0.0)) throw std::invalid_argument("SupportParams.min_floor_area must be >= 0");
  if (!(min_desk_height >= 0.0)) throw std::invalid_argument("SupportParams.min_desk_height must be >= 0");
}

std::vector<Plane> extract_planes(const cv::Mat& points, const NormalMap& normals, const PlaneParams& params) {
  params.validate();
  if (points.empty() || points.type() != CV_32FC3) {
    throw std::invalid_argument("extract_planes: points must be a non-empty CV_32FC3 organised cloud");
  }
  if (normals.normals.type() != CV_32FC3 || normals.normals.size() != points.size() ||
      normals.curvature.type() != CV_32FC1 || normals.curvature.size() != points.size()) {
    throw std::invalid_argument("extract_planes: normals must come from compute_normals() on the same cloud");
  }
  const int w = points.cols, h = points.rows;
  const size_t n = static_cast<size_t>(w) * h;
  cv::Mat pts = points.isContinuous() ? points : points.clone();
  cv::Mat nrm = normals.normals.isContinuous() ? normals.normals : normals.normals.clone();
  cv::Mat cur = normals.curvature.isContinuous() ? normals.curvature : normals.curvature.clone();
  const auto* P = pts.ptr<cv::Vec3f>();
  const auto* N = nrm.ptr<cv::Vec3f>();
  const auto* C = cur.ptr<float>();

  // Seeds in order of increasing curvature: counting sort over quantised curvature (O(n)).
  constexpr int kBins = 1024;
  const float max_c = 1.0f / 3.0f;
  std::vector<int> count(kBins + 1, 0);
  auto bin_of = [&](float c) { return std::min(kBins - 1, static_cast<int>(c / max_c * kBins)); };
  for (size_t i = 0; i < n; ++i) {
    if (std::isfinite(C[i]) && C[i] < params.max_seed_curvature) ++count[bin_of(C[i]) + 1];
  }
  std::partial_sum(count.begin(), count.end(), count.begin());
  std::vector<int> order(static_cast<size_t>(count[kBins]));
  {
    std::vector<int> pos(count.begin(), count.end() - 1);
    for (size_t i = 0; i < n; ++i) {
      if (std::isfinite(C[i]) && C[i] < params.max_seed_curvature) order[pos[bin_of(C[i])]++] = static_cast<int>(i);
    }
  }

  constexpr int kUnlabelled = -1;
  constexpr int kRejected = -2;  // visited by a region that was discarded
  std::vector<int> label(n, kUnlabelled);
  std::vector<Region> regions;
  std::vector<int> stack;
  std::vector<int> members;
  const float cos_grow = static_cast<float>(std::cos(params.max_normal_angle_deg * kDegToRad));
  const float rel_dist = static_cast<float>(params.max_relative_neighbour_distance);
  const float seed_c = static_cast<float>(params.max_seed_curvature);
  auto connected = [&](int a, int b) {
    const cv::Vec3f d = P[a] - P[b];
    const float lim = rel_dist * P[a][2];
    return d.dot(d) < lim * lim;
  };

  for (int seed : order) {
    if (label[seed] != kUnlabelled) continue;
    const int id = static_cast<int>(regions.size());
    members.clear();
    stack.clear();
    stack.push_back(seed);
    label[seed] = id;
    members.push_back(seed);
    while (!stack.empty()) {
      const int c = stack.back();
      stack.pop_back();
      const int cx = c % w, cy = c / w;
      const int nb[4] = {cx > 0 ? c - 1 : -1, cx + 1 < w ? c + 1 : -1, cy > 0 ? c - w : -1, cy + 1 < h ? c + w : -1};
      for (int q : nb) {
        if (q < 0 || label[q] != kUnlabelled || !std::isfinite(N[q][0])) continue;
        if (N[c].dot(N[q]) < cos_grow || !connected(c, q)) continue;
        label[q] = id;
        members.push_back(q);
        if (C[q] < seed_c) stack.push_back(q);
      }
    }
    Region r;
    for (int m : members) r.moments.add(P[m]);
    bool keep = static_cast<int>(members.size()) >= params.min_region_points;
    if (keep) {
      fit(r);
      keep = r.rms <= params.max_rms_residual;
    }
    if (!keep) {
      for (int m : members) label[m] = kRejected;
      continue;
    }
    regions.push_back(r);
  }

  // Merge coplanar regions (union-find; the few dozen regions make the pairwise test cheap).
  const float cos_merge = static_cast<float>(std::cos(params.merge_angle_deg * kDegToRad));
  bool merged = true;
  while (merged) {
    merged = false;
    for (size_t a = 0; a < regions.size() && !merged; ++a) {
      if (regions[a].parent >= 0) continue;
      for (size_t b = a + 1; b < regions.size() && !merged; ++b) {
        if (regions[b].parent >= 0) continue;
        const Region& ra = regions[a];
        const Region& rb = regions[b];
        if (ra.normal.dot(rb.normal) < cos_merge) continue;
        const Eigen::Vector3f ca = ra.moments.mean().cast<float>(), cb = rb.moments.mean().cast<float>();
        if (std::abs(ra.normal.dot(cb) + ra.d) > params.merge_distance ||
            std::abs(rb.normal.dot(ca) + rb.d) > params.merge_distance) {
          continue;
        }
        Region m = ra;
        m.moments.merge(rb.moments);
        fit(m);
        if (m.rms > params.max_rms_residual) continue;
        regions[a].moments = m.moments;
        regions[a].normal = m.normal;
        regions[a].d = m.d;
        regions[a].rms = m.rms;
        regions[b].parent = static_cast<int>(a);
        merged = true;
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (label[i] >= 0) label[i] = find_root(regions, label[i]);
  }

  // Expansion into adjacent unassigned points close to the plane (breadth-first from the region).
  const float cos_inlier = static_cast<float>(std::cos(params.inlier_normal_angle_deg * kDegToRad));
  const float inlier_d = static_cast<float>(params.inlier_distance);
  for (size_t i = 0; i < n; ++i) {
    if (label[i] >= 0) stack.push_back(static_cast<int>(i));
  }
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const Region& r = regions[label[c]];
    const int cx = c % w, cy = c / w;
    const int nb[4] = {cx > 0 ? c - 1 : -1, cx + 1 < w ? c + 1 : -1, cy > 0 ? c - w : -1, cy + 1 < h ? c + w : -1};
    for (int q : nb) {
      if (q < 0 || label[q] >= 0 || !finite3(P[q])) continue;
      const Eigen::Vector3f pq(P[q][0], P[q][1], P[q][2]);
      if (std::abs(r.normal.dot(pq) + r.d) > inlier_d || !connected(c, q)) continue;
      if (std::isfinite(N[q][0]) && std::abs(Eigen::Vector3f(N[q][0], N[q][1], N[q][2]).dot(r.normal)) < cos_inlier) {
        continue;
      }
      label[q] = label[c];
      stack.push_back(q);
    }
  }

  // Outputs per surviving root region.
  std::vector<int> out_index(regions.size(), -1);
  std::vector<Plane> planes;
  std::vector<Moments> final_moments;
  for (size_t i = 0; i < regions.size(); ++i) {
    if (regions[i].parent >= 0) continue;
    out_index[i] = static_cast<int>(planes.size());
    Plane p;
    p.inliers = cv::Mat::zeros(h, w, CV_8UC1);
    planes.push_back(std::move(p));
    final_moments.emplace_back();
  }
  std::vector<double> area(planes.size(), 0.0);
  std::vector<int> area_pixels(planes.size(), 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int i = y * w + x;
      if (label[i] < 0) continue;
      const int k = out_index[label[i]];
      planes[k].inliers.at<uint8_t>(y, x) = 255;
      final_moments[k].add(P[i]);
      // Pixel footprint from the parallelogram spanned by the right and lower neighbours.
      if (x + 1 < w && y + 1 < h && label[i + 1] == label[i] && label[i + w] == label[i]) {
        const cv::Vec3f du = P[i + 1] - P[i], dv = P[i + w] - P[i];
        area[k] += cv::norm(du.cross(dv));
        ++area_pixels[k];
      }
    }
  }
  for (size_t k = 0; k < planes.size(); ++k) {
    Plane& p = planes[k];
    Region r;
    r.moments = final_moments[k];
    fit(r);
    p.normal = r.normal;
    p.d = r.d;
    p.rms_residual = r.rms;
    p.inlier_count = static_cast<int>(r.moments.n);
    p.centroid = r.moments.mean().cast<float>();
    // Pixels without both neighbours (borders of the region) get the mean footprint.
    p.area = area_pixels[k] > 0 ? static_cast<float>(area[k] / area_pixels[k] * p.inlier_count) : 0.0f;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(r.moments.covariance());
    p.axis_major = es.eigenvectors().col(2).normalized().cast<float>();
    p.axis_minor = p.normal.cross(p.axis_major).normalized();
  }
  // Extents along the in-plane axes.
  std::vector<Eigen::Vector4f> mm(planes.size(), Eigen::Vector4f(1e30f, -1e30f, 1e30f, -1e30f));
  for (size_t i = 0; i < n; ++i) {
    if (label[i] < 0) continue;
    const int k = out_index[label[i]];
    const Eigen::Vector3f v = Eigen::Vector3f(P[i][0], P[i][1], P[i][2]) - planes[k].centroid;
    const float a = v.dot(planes[k].axis_major), b = v.dot(planes[k].axis_minor);
    mm[k](0) = std::min(mm[k](0), a);
    mm[k](1) = std::max(mm[k](1), a);
    mm[k](2) = std::min(mm[k](2), b);
    mm[k](3) = std::max(mm[k](3), b);
  }
  for (size_t k = 0; k < planes.size(); ++k) planes[k].extent = Eigen::Vector2f(mm[k](1) - mm[k](0), mm[k](3) - mm[k](2));
  std::sort(planes.begin(), planes.end(), [](const Plane& a, const Plane& b) { return a.inlier_count > b.inlier_count; });
  return planes;
}

std::vector<Plane> extract_planes(const cv::Mat& points, const PlaneParams& params, const NormalParams& normal_params) {
  return extract_planes(points, compute_normals(points, normal_params), params);
}

std::optional<size_t> largest_horizontal_plane(const std::vector<Plane>& planes, const Eigen::Vector3f& up,
                                               double tolerance_deg) {
  if (!(up.norm() > 0.0f)) throw std::invalid_argument("largest_horizontal_plane: up must be non-zero");
  const Eigen::Vector3f u = up.normalized();
  const float c = static_cast<float>(std::cos(tolerance_deg * kDegToRad));
  std::optional<size_t> best;
  for (size_t i = 0; i < planes.size(); ++i) {
    if (std::abs(planes[i].normal.dot(u)) < c) continue;
    if (!best || planes[i].inlier_count > planes[*best].inlier_count) best = i;
  }
  return best;
}

SupportSurfaces find_support_surfaces(const std::vector<Plane>& planes, const SupportParams& params) {
  params.validate();
  const Eigen::Vector3f u = params.up.normalized();
  const float c = static_cast<float>(std::cos(params.horizontal_tolerance_deg * kDegToRad));
  SupportSurfaces out;
  for (size_t i = 0; i < planes.size(); ++i) {
    if (std::abs(planes[i].normal.dot(u)) >= c) out.horizontal.push_back(i);
  }
  std::sort(out.horizontal.begin(), out.horizontal.end(),
            [&](size_t a, size_t b) { return planes[a].inlier_count > planes[b].inlier_count; });
  for (size_t i : out.horizontal) {
    if (planes[i].area < params.min_floor_area || planes[i].normal.dot(u) <= 0.0f) continue;
    if (!out.floor || u.dot(planes[i].centroid) < u.dot(planes[*out.floor].centroid)) out.floor = i;
  }
  if (!out.floor) return out;
  const Plane& f = planes[*out.floor];
  // Height above the floor plane: signed distance, positive on the up side.
  const float sign = f.normal.dot(u) >= 0.0f ? 1.0f : -1.0f;
  for (size_t i : out.horizontal) {
    if (i == *out.floor || planes[i].normal.dot(u) <= 0.0f) continue;  // desk tops face up
    const float hgt = sign * f.signed_distance(planes[i].centroid);
    if (hgt >= params.min_desk_height) out.desks.push_back(DeskTop{i, hgt});
  }
  return out;
}

}  // namespace mantis_fusion
