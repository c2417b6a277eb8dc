// Sliding-window Haar cascades on full scenes (Nuechter et al.): one cascade per modality (depth,
// laser reflectance) trained per class on the labelled windows of training scenes, run over an
// image pyramid with greedy NMS, and their logical AND evaluated interleaved (stage k of every
// cascade before stage k+1). Used by `mantis detect eval` for the cascade_* rows.
//
// Ranking: a window's score is the number of stages it passed plus the logistic of its margin at
// the last stage it reached, so accepted windows rank above rejected ones and PR curves can be
// drawn; windows that fail before the last `keep_last_stages` stages are dropped.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "mantis_detection/cascade.hpp"
#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/scene_dataset.hpp"

namespace mantis::detection
{

enum class CascadeModality { kDepth, kReflectance };

struct CascadeDetectorParams
{
  std::string class_name = "mug";
  int window_area = 400;             ///< canonical window area, aspect from the labels
  int num_features = 300;
  CascadeParams cascade{8, 0.995, 0.5, 40};
  int jitter_copies = 1;
  int negatives_per_image = 60;
  int stride = 2;
  double scale_step = 1.19;
  int keep_last_stages = 2;
  double nms_iou = 0.3;
  int max_detections = 50;
  std::uint64_t seed = 1;
  void validate() const;
};

class CascadeDetector
{
public:
  /// Trains on the usable labels (not difficult, not truncated) of `class_name` in `scenes`.
  /// Scenes need depth (kDepth) or reflectance (kReflectance); throws std::invalid_argument.
  static CascadeDetector train(const std::vector<SceneRecord> & scenes, CascadeModality modality,
    const CascadeDetectorParams & params);

  /// Detections (image_id 0) on one scene, best first.
  std::vector<Detection> detect(const SceneRecord & scene) const;

  /// Logical AND of two cascades on the same windows, interleaved evaluation. `a` and `b` must
  /// have the same class, window and pyramid. `stages_evaluated` (optional) receives the total.
  static std::vector<Detection> detect_and(const CascadeDetector & a, const CascadeDetector & b,
    const SceneRecord & scene, long long * stages_evaluated = nullptr);

  const Cascade & cascade() const { return cascade_; }
  cv::Size window() const { return window_; }

  /// Channel image of a scene for a modality (CV_32FC1, missing values 0).
  static cv::Mat channel(const SceneRecord & scene, CascadeModality modality);

private:
  CascadeDetectorParams params_;
  CascadeModality modality_ = CascadeModality::kDepth;
  cv::Size window_;
  double min_std_ = 0.0;
  double max_scale_ = 1.0;
  double min_scale_ = 0.5;
  std::vector<HaarFeature> features_;
  Cascade cascade_;
  std::vector<std::vector<int>> stage_features_;  ///< features each stage reads
};

/// cascade_depth, cascade_reflectance and cascade_combined detections of `class_name` on `test`
/// (image_id = scene id), trained on `train`.
std::vector<std::pair<std::string, std::vector<Detection>>> cascade_detections(
  const std::vector<SceneRecord> & train, const std::vector<SceneRecord> & test,
  const std::string & class_name, std::uint64_t seed);

}  // namespace mantis::detection
