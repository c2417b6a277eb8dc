#include "mantis_fusion/camera_model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mantis_fusion {

void PinholeCamera::validate() const {
  auto check = [](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(std::string("PinholeCamera.") + name + " must be positive and finite, got " +
                                  std::to_string(v));
    }
  };
  check(fx, "fx");
  check(fy, "fy");
  if (!std::isfinite(cx) || !std::isfinite(cy)) {
    throw std::invalid_argument("PinholeCamera.cx/cy must be finite");
  }
}

cv::Mat depth_to_points(const cv::Mat& depth, const PinholeCamera& camera) {
  camera.validate();
  if (depth.empty() || depth.type() != CV_32FC1) {
    throw std::invalid_argument("depth_to_points: depth must be a non-empty CV_32FC1 image (metres)");
  }
  const float nan = std::numeric_limits<float>::quiet_NaN();
  cv::Mat points(depth.size(), CV_32FC3);
  const float ifx = static_cast<float>(1.0 / camera.fx);
  const float ify = static_cast<float>(1.0 / camera.fy);
  for (int v = 0; v < depth.rows; ++v) {
    const float* d = depth.ptr<float>(v);
    auto* p = points.ptr<cv::Vec3f>(v);
    const float yn = (static_cast<float>(v) - static_cast<float>(camera.cy)) * ify;
    for (int u = 0; u < depth.cols; ++u) {
      const float z = d[u];
      if (!(z > 0.0f) || !std::isfinite(z)) {
        p[u] = cv::Vec3f(nan, nan, nan);
        continue;
      }
      const float xn = (static_cast<float>(u) - static_cast<float>(camera.cx)) * ifx;
      p[u] = cv::Vec3f(xn * z, yn * z, z);
    }
  }
  return points;
}

}  // namespace mantis_fusion
