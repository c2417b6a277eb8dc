#include <mantis_scanner/triangulation.hpp>

#include <opencv2/core/utility.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <stdexcept>

namespace mantis_scanner
{

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

Plane Plane::normalised() const
{
  const double n = normal.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw std::invalid_argument("Plane: normal must be a finite non-zero vector");
  }
  Plane p{normal / n, d / n};
  if (p.d < 0.0) {
    p.normal = -p.normal;
    p.d = -p.d;
  }
  return p;
}

Plane Plane::transformed(const Eigen::Isometry3d & T_new_old) const
{
  const Eigen::Vector3d x0 = -d * normal;  // closest point to the origin
  Plane p;
  p.normal = T_new_old.linear() * normal;
  p.d = -p.normal.dot(T_new_old * x0);
  return p;
}

Plane StageModel::plane_at_angle(double stage_angle_rad) const
{
  if (!rotating) {
    return base_plane;
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Matrix3d R =
    Eigen::AngleAxisd(stage_angle_rad + angle_offset_rad, axis_direction.normalized()).toRotationMatrix();
  T.linear() = R;
  T.translation() = axis_point - R * axis_point;
  return base_plane.transformed(T);
}

Plane StageModel::plane_at_ticks(double ticks) const
{
  return plane_at_angle(ticks * encoder_scale_rad_per_tick);
}

namespace
{

Eigen::Vector3d vec3(const YAML::Node & parent, const std::string & key, const std::string & file,
  const std::string & field)
{
  const YAML::Node n = parent[key];
  if (!n) {
    throw CalibrationFileError(file, field, "missing");
  }
  if (!n.IsSequence() || n.size() != 3) {
    throw CalibrationFileError(file, field, "expected a list of 3 numbers");
  }
  Eigen::Vector3d v;
  for (size_t i = 0; i < 3; ++i) {
    try {
      v[static_cast<int>(i)] = n[i].as<double>();
    } catch (const YAML::Exception &) {
      throw CalibrationFileError(file, field + "[" + std::to_string(i) + "]", "expected a number");
    }
  }
  return v;
}

double number(const YAML::Node & parent, const std::string & key, const std::string & file,
  const std::string & field)
{
  const YAML::Node n = parent[key];
  if (!n) {
    throw CalibrationFileError(file, field, "missing");
  }
  try {
    return n.as<double>();
  } catch (const YAML::Exception &) {
    throw CalibrationFileError(file, field, "expected a number");
  }
}

}  // namespace

StageModel load_laser_calibration(const std::string & path)
{
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile &) {
    throw CalibrationFileError(path, "(file)", "cannot be opened");
  } catch (const YAML::Exception & e) {
    throw CalibrationFileError(path, "(file)", std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) {
    throw CalibrationFileError(path, "(file)", "expected a YAML map with a 'plane' entry");
  }
  const YAML::Node plane = root["plane"];
  if (!plane || !plane.IsMap()) {
    throw CalibrationFileError(path, "plane", "missing (expected {normal: [nx, ny, nz], d: d})");
  }
  StageModel m;
  m.base_plane.normal = vec3(plane, "normal", path, "plane.normal");
  m.base_plane.d = number(plane, "d", path, "plane.d");
  const double nn = m.base_plane.normal.norm();
  if (std::abs(nn - 1.0) > 1e-3) {
    throw CalibrationFileError(path, "plane.normal", "must be a unit vector (norm " + std::to_string(nn) + ")");
  }
  m.base_plane.normal /= nn;
  if (const YAML::Node st = root["stage"]) {
    if (!st.IsMap()) {
      throw CalibrationFileError(path, "stage", "expected a map");
    }
    m.axis_point = vec3(st, "axis_point", path, "stage.axis_point");
    m.axis_direction = vec3(st, "axis_direction", path, "stage.axis_direction");
    if (!(m.axis_direction.norm() > 1e-9)) {
      throw CalibrationFileError(path, "stage.axis_direction", "must be non-zero");
    }
    m.axis_direction.normalize();
    m.angle_offset_rad = number(st, "angle_offset_rad", path, "stage.angle_offset_rad");
    m.encoder_scale_rad_per_tick =
      number(st, "encoder_scale_rad_per_tick", path, "stage.encoder_scale_rad_per_tick");
    m.rotating = true;
  }
  return m;
}

void save_laser_calibration(const StageModel & m, const std::string & path, double rms_mm, long points)
{
  std::ofstream os(path);
  if (!os) {
    throw std::runtime_error("cannot write laser calibration file '" + path + "'");
  }
  os << std::setprecision(12);
  const auto & n = m.base_plane.normal;
  os << "# Laser plane n.x + d = 0 in the camera optical frame (metres).\n";
  os << "plane:\n  normal: [" << n.x() << ", " << n.y() << ", " << n.z() << "]\n  d: " <<
    m.base_plane.d << "\n";
  if (m.rotating) {
    const auto & a = m.axis_point;
    const auto & w = m.axis_direction;
    os << "stage:\n  axis_point: [" << a.x() << ", " << a.y() << ", " << a.z() << "]\n";
    os << "  axis_direction: [" << w.x() << ", " << w.y() << ", " << w.z() << "]\n";
    os << "  angle_offset_rad: " << m.angle_offset_rad << "\n";
    os << "  encoder_scale_rad_per_tick: " << m.encoder_scale_rad_per_tick << "\n";
  }
  if (rms_mm >= 0.0 || points >= 0) {
    os << "fit:\n";
    if (rms_mm >= 0.0) {os << "  rms_mm: " << rms_mm << "\n";}
    if (points >= 0) {os << "  points: " << points << "\n";}
  }
  if (!os) {
    throw std::runtime_error("error while writing laser calibration file '" + path + "'");
  }
}

void TriangulationParams::validate() const
{
  auto fail = [](const std::string & w) {throw std::invalid_argument("TriangulationParams." + w);};
  if (!(min_contrast >= 0.0)) {fail("min_contrast must be >= 0");}
  if (!(max_width_px > 0.0)) {fail("max_width_px must be > 0");}
  if (!(min_ray_plane_angle_deg >= 0.0 && min_ray_plane_angle_deg < 90.0)) {
    fail("min_ray_plane_angle_deg must be in [0, 90)");
  }
  if (!(min_range_m >= 0.0 && max_range_m > min_range_m)) {fail("need 0 <= min_range_m < max_range_m");}
  if (!(gap_threshold_m > 0.0)) {fail("gap_threshold_m must be > 0");}
  if (!(max_column_gap_px >= 0.0)) {fail("max_column_gap_px must be >= 0");}
}

void SweepParams::validate() const
{
  stripe.validate();
  triangulation.validate();
  if (threads < 1 || threads > 64) {throw std::invalid_argument("SweepParams.threads must be in [1, 64]");}
  if (roi_half_width_px < 0) {throw std::invalid_argument("SweepParams.roi_half_width_px must be >= 0");}
}

namespace
{

struct PlaneF
{
  float nx, ny, nz, d;
};

PlaneF to_float(const Plane & p)
{
  return {static_cast<float>(p.normal.x()), static_cast<float>(p.normal.y()),
    static_cast<float>(p.normal.z()), static_cast<float>(p.d)};
}

// Triangulates one stripe sample; returns false when a filter rejects it.
inline bool triangulate_sample(
  const CameraModel & camera, const PlaneF & pl, const TriangulationParams & tp, float sin_min,
  const StripeProfile & prof, int v, detail::RowSample & out)
{
  out.valid = false;
  const size_t iv = static_cast<size_t>(v);
  if (prof.status[iv] != RowStatus::kFound) {
    return false;
  }
  if (prof.contrast[iv] < tp.min_contrast || prof.width[iv] > tp.max_width_px) {
    return false;
  }
  const float col = prof.column[iv];
  const Eigen::Vector3f r = camera.ray_fast(col, v);
  const float den = pl.nx * r.x() + pl.ny * r.y() + pl.nz * r.z();
  const float rn = r.norm();
  if (std::abs(den) < sin_min * rn) {
    return false;
  }
  const float t = -pl.d / den;
  if (!(t > 0.0f)) {
    return false;
  }
  const float range = t * rn;
  if (range < tp.min_range_m || range > tp.max_range_m) {
    return false;
  }
  out.column = col;
  out.x = t * r.x();
  out.y = t * r.y();
  out.z = t;
  out.intensity = prof.peak[iv];
  out.contrast = prof.contrast[iv];
  out.width = prof.width[iv];
  out.valid = true;
  return true;
}

inline void write_pixel(
  const CameraModel & camera, ScanResult & res, int u, int v, float z, float inten, float contrast,
  float width)
{
  float & d = res.depth.at<float>(v, u);
  if (!std::isnan(d) && !(z < d)) {
    return;
  }
  d = z;
  const Eigen::Vector3f r = camera.pixel_ray(u, v);
  res.cloud.at<cv::Vec4f>(v, u) = cv::Vec4f(z * r.x(), z * r.y(), z, inten);
  res.contrast.at<float>(v, u) = contrast;
  res.width.at<float>(v, u) = width;
}

// Writes a sample to its nearest pixel and, with the previous frame's sample of the same row,
// interpolates the pixels between them.
inline void merge_row(
  const CameraModel & camera, const TriangulationParams & tp, ScanResult & res, int v,
  const detail::RowSample * prev, const detail::RowSample & cur)
{
  if (!cur.valid) {
    return;
  }
  const int w = camera.width();
  const int un = static_cast<int>(std::lround(cur.column));
  if (un >= 0 && un < w) {
    write_pixel(camera, res, un, v, cur.z, cur.intensity, cur.contrast, cur.width);
  }
  if (prev == nullptr || !prev->valid) {
    return;
  }
  const float dc = cur.column - prev->column;
  if (std::abs(cur.z - prev->z) > tp.gap_threshold_m || std::abs(dc) > tp.max_column_gap_px) {
    return;
  }
  const float lo = std::min(cur.column, prev->column);
  const float hi = std::max(cur.column, prev->column);
  const int u0 = std::max(0, static_cast<int>(std::ceil(lo)));
  const int u1 = std::min(w - 1, static_cast<int>(std::floor(hi)));
  for (int u = u0; u <= u1; ++u) {
    const float a = dc != 0.0f ? (static_cast<float>(u) - prev->column) / dc : 0.0f;
    write_pixel(camera, res, u, v, prev->z + a * (cur.z - prev->z),
      prev->intensity + a * (cur.intensity - prev->intensity),
      prev->contrast + a * (cur.contrast - prev->contrast),
      prev->width + a * (cur.width - prev->width));
  }
}

void init_result(const CameraModel & camera, ScanResult & res)
{
  const cv::Size sz(camera.width(), camera.height());
  res.depth.create(sz, CV_32FC1);
  res.depth.setTo(cv::Scalar::all(kNaN));
  res.cloud.create(sz, CV_32FC4);
  res.cloud.setTo(cv::Scalar::all(kNaN));
  res.contrast.create(sz, CV_32FC1);
  res.contrast.setTo(cv::Scalar::all(kNaN));
  res.width.create(sz, CV_32FC1);
  res.width.setTo(cv::Scalar::all(kNaN));
  res.samples.clear();
  res.frames = 0;
}

void roi_from_previous(
  const StripeProfile & prev, int cols, int half_width, std::vector<ColumnRange> & ranges)
{
  ranges.resize(static_cast<size_t>(prev.rows()));
  for (int v = 0; v < prev.rows(); ++v) {
    ColumnRange & r = ranges[static_cast<size_t>(v)];
    if (prev.found(v)) {
      const int c = static_cast<int>(std::lround(prev.column[static_cast<size_t>(v)]));
      r.begin = std::max(0, c - half_width);
      r.end = std::min(cols, c + half_width + 1);
    } else {
      r.begin = 0;
      r.end = cols;
    }
  }
}

void append_points(
  const std::vector<detail::RowSample> & rows, int frame, std::vector<ScanPoint> & out)
{
  for (size_t v = 0; v < rows.size(); ++v) {
    const auto & s = rows[v];
    if (s.valid) {
      out.push_back({s.x, s.y, s.z, s.intensity, s.contrast, s.width, s.column, static_cast<int>(v), frame});
    }
  }
}

float sin_min_of(const TriangulationParams & tp)
{
  return static_cast<float>(std::sin(tp.min_ray_plane_angle_deg * M_PI / 180.0));
}

}  // namespace

size_t triangulate_profile(
  const CameraModel & camera, const Plane & laser_plane, const StripeProfile & profile,
  const TriangulationParams & params, int frame_index, std::vector<ScanPoint> & out)
{
  params.validate();
  if (profile.rows() != camera.height()) {
    throw std::invalid_argument("triangulate_profile: profile rows differ from the camera height");
  }
  const PlaneF pl = to_float(laser_plane);
  const float smin = sin_min_of(params);
  std::vector<detail::RowSample> rows(static_cast<size_t>(profile.rows()));
  for (int v = 0; v < profile.rows(); ++v) {
    triangulate_sample(camera, pl, params, smin, profile, v, rows[static_cast<size_t>(v)]);
  }
  const size_t before = out.size();
  append_points(rows, frame_index, out);
  return out.size() - before;
}

size_t ScanResult::valid_pixels() const
{
  if (depth.empty()) {
    return 0;
  }
  size_t n = 0;
  for (int v = 0; v < depth.rows; ++v) {
    const float * p = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      n += std::isnan(p[u]) ? 0 : 1;
    }
  }
  return n;
}

SweepProcessor::SweepProcessor(const CameraModel & camera, const SweepParams & params)
: camera_(camera), params_(params), extractor_(params.stripe)
{
  params_.validate();
  start_sweep();
}

void SweepProcessor::start_sweep()
{
  init_result(camera_, result_);
  for (int i = 0; i < 2; ++i) {
    profiles_[i].resize(camera_.height());
    samples_[i].assign(static_cast<size_t>(camera_.height()), detail::RowSample{});
  }
  current_ = 0;
}

void SweepProcessor::add_frame(const cv::Mat & frame, const StageModel & stage, double stage_angle_rad)
{
  add_frame(frame, stage.plane_at_angle(stage_angle_rad));
}

void SweepProcessor::add_frame(const cv::Mat & frame, const Plane & laser_plane)
{
  if (frame.cols != camera_.width() || frame.rows != camera_.height()) {
    throw std::invalid_argument("SweepProcessor::add_frame: frame size " + std::to_string(frame.cols) +
            "x" + std::to_string(frame.rows) + " differs from the camera's " +
            std::to_string(camera_.width()) + "x" + std::to_string(camera_.height()));
  }
  const int prev = current_;
  const int cur = result_.frames == 0 ? current_ : 1 - current_;
  const bool roi = params_.roi_half_width_px > 0 && result_.frames > 0;
  if (roi) {
    roi_from_previous(profiles_[prev], camera_.width(), params_.roi_half_width_px, ranges_);
  }
  extractor_.check_frame(frame);
  const PlaneF pl = to_float(laser_plane);
  const float smin = sin_min_of(params_.triangulation);
  const bool has_prev = result_.frames > 0;
  const std::vector<ColumnRange> * ranges = roi ? &ranges_ : nullptr;
  // One pass per row block: extraction, triangulation and raster merge (rows are independent).
  auto body = [&](const cv::Range & rows) {
      extractor_.extract_rows(frame, profiles_[cur], ranges, rows.start, rows.end);
      for (int v = rows.start; v < rows.end; ++v) {
        const size_t iv = static_cast<size_t>(v);
        detail::RowSample & s = samples_[cur][iv];
        triangulate_sample(camera_, pl, params_.triangulation, smin, profiles_[cur], v, s);
        merge_row(camera_, params_.triangulation, result_, v, has_prev ? &samples_[prev][iv] : nullptr, s);
      }
    };
  if (params_.threads <= 1) {
    body(cv::Range(0, camera_.height()));
  } else {
    cv::parallel_for_(cv::Range(0, camera_.height()), body, params_.threads);
  }
  if (params_.keep_samples) {
    append_points(samples_[cur], result_.frames, result_.samples);
  }
  current_ = cur;
  ++result_.frames;
}

ScanResult SweepProcessor::take_result()
{
  ScanResult r = std::move(result_);
  result_ = ScanResult{};
  start_sweep();
  return r;
}

ScanResult resample_sweep(
  const CameraModel & camera, const TriangulationParams & params,
  const std::vector<StripeProfile> & profiles, const std::vector<Plane> & planes)
{
  params.validate();
  if (profiles.size() != planes.size()) {
    throw std::invalid_argument("resample_sweep: need one laser plane per profile");
  }
  ScanResult res;
  init_result(camera, res);
  const float smin = sin_min_of(params);
  const size_t rows = static_cast<size_t>(camera.height());
  std::vector<std::vector<detail::RowSample>> tri(profiles.size());
  for (size_t k = 0; k < profiles.size(); ++k) {
    if (profiles[k].rows() != camera.height()) {
      throw std::invalid_argument("resample_sweep: profile " + std::to_string(k) +
              " rows differ from the camera height");
    }
    tri[k].assign(rows, detail::RowSample{});
    const PlaneF pl = to_float(planes[k]);
    for (int v = 0; v < camera.height(); ++v) {
      triangulate_sample(camera, pl, params, smin, profiles[k], v, tri[k][static_cast<size_t>(v)]);
    }
  }
  for (size_t k = 0; k < profiles.size(); ++k) {
    for (int v = 0; v < camera.height(); ++v) {
      const size_t iv = static_cast<size_t>(v);
      merge_row(camera, params, res, v, k > 0 ? &tri[k - 1][iv] : nullptr, tri[k][iv]);
    }
    append_points(tri[k], static_cast<int>(k), res.samples);
  }
  res.frames = static_cast<int>(profiles.size());
  return res;
}

ScanResult process_sweep(
  const CameraModel & camera, const SweepParams & params, const std::vector<cv::Mat> & frames,
  const std::vector<Plane> & planes)
{
  params.validate();
  if (frames.size() != planes.size()) {
    throw std::invalid_argument("process_sweep: need one laser plane per frame");
  }
  const StripeExtractor extractor(params.stripe);
  std::vector<StripeProfile> profiles(frames.size());
  std::vector<ColumnRange> ranges;
  for (size_t k = 0; k < frames.size(); ++k) {
    const bool roi = params.roi_half_width_px > 0 && k > 0;
    if (roi) {
      roi_from_previous(profiles[k - 1], camera.width(), params.roi_half_width_px, ranges);
    }
    extractor.extract(frames[k], profiles[k], roi ? &ranges : nullptr, 1);
  }
  ScanResult res = resample_sweep(camera, params.triangulation, profiles, planes);
  if (!params.keep_samples) {
    res.samples.clear();
  }
  return res;
}

}  // namespace mantis_scanner
