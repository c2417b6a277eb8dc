// Synthetic "mug versus picture of a mug" scenes for tests and benchmarks.
//
// A scene is a textured, cluttered background on a wall plane, with mug-like objects (a shaded
// bright body and a handle ring) that stand out in depth, and pictures: the same 2-D appearance
// printed flat, either on the wall (implausible metric size) or on a flat board at a plausible
// distance. A vision-only detector cannot tell the two apart; depth can.
#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "mantis_detection/evaluation.hpp"

namespace mantis::detection
{

struct SyntheticSceneParams
{
  cv::Size size{160, 120};
  double fx = 160.0;           ///< focal length in pixels (fy = fx, principal point at centre)
  int num_mugs = 2;
  int num_pictures = 2;
  double mug_width = 0.11;     ///< metres, body plus handle (= box width)
  double mug_height = 0.10;    ///< metres (= box height)
  double min_depth = 0.55;     ///< metres, object distance range
  double max_depth = 0.73;
  double wall_depth = 2.0;     ///< metres, background plane at the image centre
  double depth_noise = 0.001;  ///< metres, Gaussian
  /// Cans: 3-D distractors of the mug's size and curvature with a different appearance (dark,
  /// striped, no handle), so that 3-D shape alone cannot tell them from mugs.
  int num_cans = 0;
  int clutter = 6;             ///< random background rectangles
  std::uint64_t seed = 1;
};

struct SyntheticScene
{
  cv::Mat image;               ///< CV_8UC1
  cv::Mat depth;               ///< CV_32FC1 metres
  double fx = 0.0;
  double fy = 0.0;
  std::vector<Box> mugs;       ///< ground truth
  std::vector<Box> pictures;   ///< flat distractors (not objects)
  std::vector<Box> cans;       ///< 3-D distractors (not objects)
};

void validate(const SyntheticSceneParams & params);

SyntheticScene render_mug_scene(const SyntheticSceneParams & params);

}  // namespace mantis::detection
