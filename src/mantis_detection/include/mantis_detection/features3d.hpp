// 3-D features of a candidate window and their logistic combination with the 2-D detector's
// score (Gould et al., "Multi-modal robotic perception").
//
// For the pixels of a window with depth, back-projected through the camera intrinsics: height above
// the floor plane (mean, std, min, max), distance from the camera (mean, std), surface variation
// (RMS residual of a least-squares plane), surface orientation (|fitted normal . up|), support
// (signed distance from the window's lowest point to the supporting plane, |support normal . up|),
// metric width and height (pixel size x median depth / focal length) and the valid-depth fraction.
// A logistic regression (IRLS with L2 on standardised features) combines them with the 2-D log-odds.
//
// Where the laser got no return is a cue of its own: a dark object (most staplers) returns too
// little light for the scanner, so the fused depth there is the MRF's fill from the desk around it
// and shows no object. The return features say where the scanner's own depth is missing: in the
// window, in its central half and in bands beside, above and below it.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mantis_detection/evaluation.hpp"

namespace mantis::detection
{

struct CameraIntrinsics
{
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
};

/// Plane n . p + d = 0 in the camera frame, |n| = 1, n pointing up (away from the ground).
struct Plane
{
  Eigen::Vector3d normal{0.0, -1.0, 0.0};
  double offset = 0.0;
  double distance(const Eigen::Vector3d & p) const { return normal.dot(p) + offset; }
};

inline constexpr int kNumFeatures3d = 13;

/// Names of the features, in order.
const std::array<const char *, kNumFeatures3d> & feature3d_names();

/// Features of `box` (pixels) in `depth` (CV_32FC1 metres, NaN = missing). Without a floor the
/// height features use the camera's up direction (-y) through the camera centre; without a support
/// plane the support features are 0. A window with fewer than 3 valid pixels gives all-zero
/// geometry and a valid fraction below 3 / area.
Eigen::VectorXd compute_features3d(const cv::Mat & depth, const Box & box,
  const CameraIntrinsics & intrinsics, const std::optional<Plane> & floor = std::nullopt,
  const std::optional<Plane> & support = std::nullopt);

inline constexpr int kNumReturnFeatures = 6;

/// Names of the return features, in order.
const std::array<const char *, kNumReturnFeatures> & return_feature_names();

/// Fractions of pixels without a laser return (`scanner_depth` CV_32FC1 metres on the image
/// raster, NaN or <= 0 = no return) in `box`, in its central half (half its width and height),
/// and in the bands of half its width left and right of it and of half its height above and below
/// it. Regions are clipped to the image; a band wholly outside it takes the window's fraction (no
/// contrast either way); a window wholly outside gives zeros.
Eigen::VectorXd compute_return_features(const cv::Mat & scanner_depth, const Box & box);

/// `box` moved halfway towards the no-return region it lies on: the connected region (4-neighbour)
/// of pixels without a laser return, within `box` grown by 35 % of its size on each side, that
/// covers most of `box`; when that region has more pixels than a fifth of the box's area and its
/// bounding box overlaps `box` by IoU > 0.3, each of x, y, w, h becomes the mean of the two.
/// Otherwise `box` unchanged. A laser-dark object (a stapler of most colours) is such a region
/// (with its laser shadow), and a detection on part of it grows towards the whole.
Box refine_box_from_returns(const cv::Mat & scanner_depth, const Box & box);

struct LogisticParams
{
  double l2 = 1e-2;         ///< ridge penalty on the (standardised) weights, not the bias
  int max_iterations = 50;
  double tolerance = 1e-8;  ///< stop when the largest weight change falls below this
  /// Inputs at this index and after also enter squared (the square of the standardised value), so
  /// the model can learn a band -- "metric width near 8 cm", not only "wider is better": with the
  /// linear term this is a diagonal Gaussian log-likelihood ratio per input. -1 = linear only.
  int squared_from = -1;
};

void validate(const LogisticParams & params);

/// Binary logistic regression fitted by iteratively reweighted least squares. Deterministic (no
/// random initialisation: weights start at zero).
class LogisticRegression
{
public:
  /// Rows of x are samples; labels 0 or 1.
  void fit(const Eigen::MatrixXd & x, const std::vector<int> & labels, const LogisticParams & params = {});
  double probability(const Eigen::VectorXd & x) const;
  /// Log-odds w . [z, z_s^2] + b, z = standardise(x), z_s the squared inputs (squared_from on).
  double decision(const Eigen::VectorXd & x) const;
  /// Number of inputs x has.
  Eigen::Index inputs() const { return mean_.size(); }
  /// Linear weights, then those of the squared inputs.
  const Eigen::VectorXd & weights() const { return w_; }
  double bias() const { return b_; }
  /// First squared input, -1 when none.
  int squared_from() const { return squared_from_; }
  int iterations() const { return iterations_; }
  bool fitted() const { return w_.size() > 0; }

  /// Model file text (YAML): mean, scale, weights, bias. from_yaml throws std::invalid_argument
  /// naming the missing or malformed field.
  std::string to_yaml() const;
  static LogisticRegression from_yaml(const std::string & text);

private:
  Eigen::VectorXd mean_;
  Eigen::VectorXd scale_;
  Eigen::VectorXd w_;
  double b_ = 0.0;
  int squared_from_ = -1;
  int iterations_ = 0;
};

/// [2-D score, 3-D features...] as one row for the combination.
Eigen::VectorXd combine_features(double score_2d, const Eigen::VectorXd & features_3d);

}  // namespace mantis::detection
