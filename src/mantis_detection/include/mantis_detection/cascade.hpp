// Haar-feature cascades with Gentle AdaBoost stages (Nuechter et al., after Viola-Jones and
// Lienhart): upright and 45-degree rotated integral images, edge / line / centre-surround features
// normalised by the window's standard deviation, stages grown until they reach a target hit rate
// and false-alarm rate on their training data, one cascade per modality (depth, intensity or
// reflectance) and their combination by logical AND, evaluated serially or interleaved.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "mantis_detection/boosting.hpp"

namespace mantis::detection
{

/// Upright, squared and 45-degree-tilted integral images of one CV_32FC1 image.
class IntegralImages
{
public:
  explicit IntegralImages(const cv::Mat & image);
  /// Sum over the upright rectangle [x, x+w) x [y, y+h).
  double rect_sum(int x, int y, int w, int h) const;
  double rect_sq_sum(int x, int y, int w, int h) const;
  /// Sum over the 45-degree rectangle whose top corner is pixel (x, y), extending w steps down-right
  /// and h steps down-left (Lienhart and Maydt 2002); it covers 2 w h pixels.
  double tilted_sum(int x, int y, int w, int h) const;
  cv::Size size() const { return size_; }

private:
  cv::Mat sum_;
  cv::Mat sq_;
  cv::Mat tilted_;
  cv::Size size_;
};

struct WeightedRect
{
  cv::Rect rect;
  double weight = 0.0;
};

enum class HaarType : int
{
  kEdgeHorizontal = 0, kEdgeVertical, kLineHorizontal, kLineVertical, kCentreSurround,
  kEdgeTilted, kLineTilted
};

struct HaarFeature
{
  HaarType type = HaarType::kEdgeHorizontal;
  bool tilted = false;
  int num_rects = 0;
  std::array<WeightedRect, 3> rects{};
  /// Weighted sum divided by (area of the first rectangle x max(window std, min_std)).
  double evaluate(const IntegralImages & ii, cv::Point origin, cv::Size window, double min_std) const;
};

/// `count` features drawn at random (seeded) over all types, positions and sizes that fit `window`.
std::vector<HaarFeature> generate_haar_features(cv::Size window, int count, std::uint64_t seed);

/// Feature rows for windows (CV_32FC1, each of `window` size).
FeatureMatrix haar_feature_matrix(const std::vector<cv::Mat> & windows,
  const std::vector<HaarFeature> & features, double min_std);

struct CascadeParams
{
  int max_stages = 10;
  double stage_hit_rate = 0.99;     ///< per stage, on its training positives
  double stage_false_alarm = 0.5;   ///< per stage, on its training negatives
  int max_stumps_per_stage = 60;
};

void validate(const CascadeParams & params);

struct CascadeStage
{
  BoostedClassifier classifier;  ///< the stage's stumps
  double threshold = 0.0;        ///< window passes when score >= threshold
  double hit_rate = 0.0;         ///< measured on the stage's training data
  double false_alarm = 0.0;
};

class Cascade
{
public:
  /// Stage k is trained on all positives and on the negatives passed by stages 0..k-1; training
  /// stops at max_stages or when no negative is left.
  void train(const FeatureMatrix & positives, const FeatureMatrix & negatives, const CascadeParams & params);
  bool accept(const float * features) const;
  /// Stages passed before the first rejection (num_stages() when accepted).
  int stages_passed(const float * features) const;
  bool stage_accepts(int stage, const float * features) const;
  int num_stages() const { return static_cast<int>(stages_.size()); }
  const std::vector<CascadeStage> & stages() const { return stages_; }

private:
  std::vector<CascadeStage> stages_;
};

struct CombinedResult
{
  bool accepted = false;
  int stages_evaluated = 0;
};

/// Logical AND of several cascades (one per modality, features[i] for cascades[i]). Serial runs
/// each cascade to its end before the next; interleaved alternates stage k of every cascade
/// before stage k+1. Both give the same decision; they differ in the stages evaluated.
CombinedResult combine_serial(const std::vector<const Cascade *> & cascades,
  const std::vector<const float *> & features);
CombinedResult combine_interleaved(const std::vector<const Cascade *> & cascades,
  const std::vector<const float *> & features);

}  // namespace mantis::detection
