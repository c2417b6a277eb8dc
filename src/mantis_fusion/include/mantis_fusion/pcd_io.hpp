#pragma once
/// @file pcd_io.hpp
/// Reading organised PCD files (any PCD encoding PCL reads: ascii, binary, binary_compressed) into
/// OpenCV images, without exposing PCL types.

#include <string>

#include <opencv2/core.hpp>

namespace mantis_fusion {

struct OrganizedCloud {
  cv::Mat points;  ///< CV_32FC3 x y z (NaN = missing), height x width of the PCD
  cv::Mat bgr;     ///< CV_8UC3 colour from an `rgb` or `rgba` field; empty when absent
  cv::Mat label;   ///< CV_32SC1 from a `label` field; empty when absent
};

/// Throws std::runtime_error naming the file when it cannot be read, is not organised
/// (height == 1), or lacks float x/y/z fields.
OrganizedCloud load_organized_pcd(const std::string& path);

}  // namespace mantis_fusion
