#include "mantis_sim/laser_scanner.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "parallel.hpp"

namespace mantis_sim
{

Eigen::Vector3d LaserGeometry::beam(double theta) const
{
  return Eigen::AngleAxisd(theta + angle_offset, axis.normalized()) * zero_direction.normalized();
}

LaserPlane LaserGeometry::plane(double theta) const
{
  const Eigen::AngleAxisd R(theta + angle_offset, axis.normalized());
  const Eigen::Vector3d b = R * zero_direction.normalized();
  const Eigen::Vector3d f = R * fan_direction.normalized();
  LaserPlane p;
  p.normal = b.cross(f).normalized();
  p.offset = p.normal.dot(origin);
  return p;
}

LaserGeometry apply_calibration_error(const LaserGeometry& nominal, const LaserCalibrationError& e)
{
  LaserGeometry g = nominal;
  g.origin = nominal.origin + e.origin_offset;
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(e.axis_tilt_x, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(e.axis_tilt_z, Eigen::Vector3d::UnitZ()))
                                 .toRotationMatrix();
  g.axis = (tilt * nominal.axis).normalized();
  g.zero_direction = (tilt * nominal.zero_direction).normalized();
  const Eigen::Vector3d fan = tilt * nominal.fan_direction;
  g.fan_direction = (Eigen::AngleAxisd(e.sheet_tilt, g.zero_direction) * fan).normalized();
  g.angle_offset = nominal.angle_offset + e.angle_offset;
  return g;
}

void LaserScannerParams::validate() const
{
  auto bad = [](const std::string& f, const std::string& what) {
    throw std::invalid_argument("LaserScannerParams." + f + ": " + what);
  };
  if (frames < 1 || frames > 100000) {
    bad("frames", "expected 1..100000, got " + std::to_string(frames));
  }
  if (!(sweep_range > 0 && sweep_range < M_PI)) {
    bad("sweep_range", "expected (0, pi) rad");
  }
  if (!(std::abs(sweep_center) < M_PI / 2)) {
    bad("sweep_center", "expected |value| < pi/2 rad");
  }
  if (encoder_ticks < 16) {
    bad("encoder_ticks", "expected >= 16");
  }
  if (!(frame_period > 0)) {
    bad("frame_period", "expected > 0 s");
  }
  if (!(sheet_sigma > 0 && sheet_sigma < 0.05)) {
    bad("sheet_sigma", "expected (0, 0.05) m");
  }
  if (!(blur_sigma >= 0.3 && blur_sigma < 10)) {
    bad("blur_sigma", "expected [0.3, 10) px");
  }
  if (!(peak >= 0 && peak < 10000)) {
    bad("peak", "expected [0, 10000)");
  }
  if (noise_bank < 1 || noise_bank > 64) {
    bad("noise_bank", "expected 1..64");
  }
  if (threads < 1 || threads > 256) {
    bad("threads", "expected 1..256");
  }
  if (nominal.axis.norm() < 1e-9 || nominal.zero_direction.norm() < 1e-9 || nominal.fan_direction.norm() < 1e-9) {
    bad("nominal", "axis, zero_direction and fan_direction must be non-zero");
  }
  effects.validate();
}

struct LaserSweep::Impl
{
  const Renderer* renderer = nullptr;
  CameraIntrinsics K;
  Eigen::Isometry3d T_world_camera;
  LaserScannerParams params;
  LaserGeometry truth;
  RenderResult ambient;
  GBuffer g;
  std::vector<cv::Mat> bank;
  double half_diag2 = 1.0;

  double angle(int i) const
  {
    const int n = params.frames;
    const double a0 = params.sweep_center - params.sweep_range / 2;
    return n == 1 ? params.sweep_center : a0 + params.sweep_range * i / (n - 1);
  }
  double encoder(int i) const
  {
    const double q = 2 * M_PI / params.encoder_ticks;
    return std::round(angle(i) / q) * q;
  }
};

LaserSweep::LaserSweep(const Renderer& renderer, const CameraIntrinsics& K, const Eigen::Isometry3d& T_world_camera,
                       const LaserScannerParams& params)
  : impl_(std::make_unique<Impl>())
{
  params.validate();
  K.validate();
  Impl& I = *impl_;
  I.renderer = &renderer;
  I.K = K;
  I.T_world_camera = T_world_camera;
  I.params = params;
  I.truth = apply_calibration_error(params.nominal, params.calibration_error);
  RenderOptions opt;
  opt.effects = params.effects;
  opt.effects.noise_sigma = 0.0;
  I.ambient = renderer.render(K, T_world_camera, opt, &I.g);
  I.half_diag2 = 0.25 * (static_cast<double>(K.width) * K.width + static_cast<double>(K.height) * K.height);
  I.bank.resize(params.noise_bank);
  const float sigma = static_cast<float>(params.effects.noise_sigma);
  detail::parallel_for(params.noise_bank, params.threads, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      cv::Mat img = I.ambient.rgb.clone();
      if (sigma > 0) {
        uint8_t* p = img.ptr<uint8_t>();
        const size_t n = img.total() * 3;
        const uint64_t base = detail::hash64(params.seed * 1000003ull + static_cast<uint64_t>(b) + 0xabcdefull);
        for (size_t k = 0; k < n; ++k) {
          const float v = p[k] + sigma * detail::hash_gauss(detail::hash64(base + k));
          p[k] = static_cast<uint8_t>(std::clamp(std::lround(v), 0l, 255l));
        }
      }
      I.bank[b] = img;
    }
  });
}

LaserSweep::~LaserSweep() = default;

int LaserSweep::frame_count() const
{
  return impl_->params.frames;
}
double LaserSweep::stage_angle(int i) const
{
  return impl_->angle(i);
}
double LaserSweep::encoder_angle(int i) const
{
  return impl_->encoder(i);
}
LaserPlane LaserSweep::true_plane(int i) const
{
  return impl_->truth.plane(impl_->angle(i));
}
LaserPlane LaserSweep::nominal_plane(int i) const
{
  return impl_->params.nominal.plane(impl_->encoder(i));
}
const LaserGeometry& LaserSweep::true_geometry() const
{
  return impl_->truth;
}
const LaserGeometry& LaserSweep::nominal_geometry() const
{
  return impl_->params.nominal;
}
const cv::Mat& LaserSweep::ambient_image() const
{
  return impl_->ambient.rgb;
}
const RenderResult& LaserSweep::ambient_render() const
{
  return impl_->ambient;
}
const CameraIntrinsics& LaserSweep::intrinsics() const
{
  return impl_->K;
}

LaserFrame LaserSweep::frame(int index) const
{
  const Impl& I = *impl_;
  if (index < 0 || index >= I.params.frames) {
    throw std::out_of_range("LaserSweep::frame: index " + std::to_string(index) + " outside 0.." +
                            std::to_string(I.params.frames - 1));
  }
  const LaserScannerParams& P = I.params;
  LaserFrame f;
  f.index = index;
  f.time = index * P.frame_period;
  f.stage_angle = I.angle(index);
  f.encoder_angle = I.encoder(index);
  f.true_plane = I.truth.plane(f.stage_angle);
  f.nominal_plane = P.nominal.plane(f.encoder_angle);
  const size_t pick = detail::hash64(P.seed + static_cast<uint64_t>(index) * 7919ull) % I.bank.size();
  f.image = I.bank[pick].clone();

  const int W = I.g.width;
  const int H = I.g.height;
  const Eigen::Vector3f n = f.true_plane.normal.cast<float>();
  const float d = static_cast<float>(f.true_plane.offset);
  const Eigen::Vector3d o = I.truth.origin;
  const Eigen::Vector3d beam = I.truth.beam(f.stage_angle);
  const Eigen::Vector3d o_world = I.T_world_camera * o;
  const Eigen::Matrix3d R_wc = I.T_world_camera.linear();
  std::vector<float> s(W);
  std::vector<float> acc(W, 0.0f);
  for (int v = 0; v < H; ++v) {
    const size_t row = static_cast<size_t>(v) * W;
    for (int u = 0; u < W; ++u) {
      s[u] = n.dot(I.g.point[row + u]) - d;  // NaN where nothing was hit
    }
    int lo = W;
    int hi = -1;
    for (int u = 0; u + 1 < W; ++u) {
      const float s0 = s[u];
      const float s1 = s[u + 1];
      if (!(std::abs(s0) < 0.05f) || !(std::abs(s1) < 0.05f)) {
        continue;
      }
      if (!((s0 <= 0.0f && s1 > 0.0f) || (s0 > 0.0f && s1 <= 0.0f))) {
        continue;
      }
      const Eigen::Vector3f& p0 = I.g.point[row + u];
      const Eigen::Vector3f& p1 = I.g.point[row + u + 1];
      if (std::abs(p0.z() - p1.z()) > 0.01f + 0.03f * p0.z()) {
        continue;  // depth discontinuity: the plane meets two different surfaces
      }
      const double t = s0 / (s0 - s1);
      const double ustar = u + t;
      const Eigen::Vector3d p = (p0 + static_cast<float>(t) * (p1 - p0)).cast<double>();
      const size_t near = row + u + (t > 0.5 ? 1 : 0);
      const Eigen::Vector3d nn = I.g.normal[near].cast<double>();
      const Eigen::Vector3d to_laser = o - p;
      const double r = to_laser.norm();
      const double cos_i = nn.dot(to_laser) / r;
      if (cos_i <= 0.0) {
        continue;  // surface faces away from the laser
      }
      if ((p - o).dot(beam) <= 0.0) {
        continue;  // behind the laser
      }
      const double intensity = P.peak * I.g.laser_reflectance[near] * (1.0 - I.g.specular[near]) * cos_i / r;
      if (intensity < 0.5) {
        continue;
      }
      // Laser shadow: the surface point must see the laser origin.
      const Eigen::Vector3d p_world = I.T_world_camera * p + R_wc * nn * 5e-4;
      if (I.renderer->occluded(p_world, o_world, 1e-3)) {
        continue;
      }
      const double du = ustar - I.K.cx;
      const double dv = v - I.K.cy;
      const double gain = P.effects.exposure * (1.0 - P.effects.vignetting * (du * du + dv * dv) / I.half_diag2);
      const double ds = std::abs(static_cast<double>(s1) - s0);
      const double sheet_px = P.sheet_sigma / std::max(ds, 1e-9);
      const double sigma = std::sqrt(P.blur_sigma * P.blur_sigma + sheet_px * sheet_px);
      const double reach = std::min(3.5 * sigma, 40.0);
      const int k0 = std::max(0, static_cast<int>(std::ceil(ustar - reach)));
      const int k1 = std::min(W - 1, static_cast<int>(std::floor(ustar + reach)));
      const double inv = 1.0 / (2 * sigma * sigma);
      const double amp = intensity * gain;
      for (int k = k0; k <= k1; ++k) {
        const double x = k - ustar;
        acc[k] += static_cast<float>(amp * std::exp(-x * x * inv));
      }
      lo = std::min(lo, k0);
      hi = std::max(hi, k1);
    }
    if (hi >= lo) {
      uint8_t* px = f.image.ptr<uint8_t>(v);
      for (int k = lo; k <= hi; ++k) {
        for (int c = 0; c < 3; ++c) {
          const float val = px[3 * k + c] + acc[k] * static_cast<float>(P.channel_gain[c]);
          px[3 * k + c] = static_cast<uint8_t>(std::min(255.0f, std::round(val)));
        }
        acc[k] = 0.0f;
      }
    }
  }
  return f;
}

void LaserSweep::for_each(const std::function<void(const LaserFrame&)>& callback) const
{
  const int n = frame_count();
  const int batch = 4 * impl_->params.threads;
  std::vector<LaserFrame> frames(batch);
  for (int b0 = 0; b0 < n; b0 += batch) {
    const int count = std::min(batch, n - b0);
    detail::parallel_for(count, impl_->params.threads, 1, [&](int64_t i0, int64_t i1) {
      for (int64_t i = i0; i < i1; ++i) {
        frames[i] = frame(b0 + static_cast<int>(i));
      }
    });
    for (int i = 0; i < count; ++i) {
      callback(frames[i]);
    }
  }
}

const LaserFrame& LaserSweep::Iterator::operator*()
{
  if (current_index_ != index_) {
    current_ = sweep_->frame(index_);
    current_index_ = index_;
  }
  return current_;
}

}  // namespace mantis_sim
