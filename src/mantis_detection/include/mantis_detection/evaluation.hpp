// Detection evaluation after PASCAL VOC 2007: greedy matching by descending score, IoU > 0.5 with
// an unmatched ground-truth box of the same class is a true positive, duplicates are false
// positives, 11-point interpolated average precision, maximum F1 over score thresholds, and greedy
// non-maximum suppression.
#pragma once

#include <cstddef>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace mantis::detection
{

/// Axis-aligned box in pixels: top-left corner (x, y), width w, height h (COCO layout).
struct Box
{
  double x = 0.0;
  double y = 0.0;
  double w = 0.0;
  double h = 0.0;
};

/// Intersection over union of two boxes; 0 when either is empty.
double iou(const Box & a, const Box & b);

/// One detector output in one image.
struct Detection
{
  int image_id = 0;
  std::string class_name;
  Box box;
  double score = 0.0;
};

/// One labelled object. A `difficult` (ignore) box is not counted as a positive; a detection
/// matching it is neither a true nor a false positive.
struct GroundTruth
{
  int image_id = 0;
  std::string class_name;
  Box box;
  bool difficult = false;
};

/// One point of the precision-recall curve: the detections with score >= threshold.
struct PrPoint
{
  double threshold = 0.0;
  double precision = 0.0;
  double recall = 0.0;
};

struct ClassEvaluation
{
  std::string class_name;
  int num_ground_truth = 0;   ///< non-difficult ground-truth boxes
  int num_detections = 0;     ///< detections counted (matches to difficult boxes excluded)
  int true_positives = 0;     ///< over all detections
  std::vector<PrPoint> curve; ///< one point per distinct score, descending threshold
  double average_precision = 0.0;
  double max_f1 = 0.0;
  double max_f1_threshold = 0.0;
};

struct EvaluationParams
{
  double iou_threshold = 0.5; ///< a match needs IoU strictly greater than this
};

/// Throws std::invalid_argument when a parameter is out of range.
void validate(const EvaluationParams & params);

/// Evaluates the detections of one class against the ground truth of that class (entries of
/// other classes are ignored).
ClassEvaluation evaluate_class(
  const std::vector<Detection> & detections, const std::vector<GroundTruth> & ground_truth,
  const std::string & class_name, const EvaluationParams & params = {});

/// Per-class evaluation for every class present in detections or ground truth.
std::map<std::string, ClassEvaluation> evaluate(
  const std::vector<Detection> & detections, const std::vector<GroundTruth> & ground_truth,
  const EvaluationParams & params = {});

/// 11-point interpolated AP: mean over r in {0, 0.1, ..., 1} of the maximum precision at
/// recall >= r (0 when no point reaches r).
double interpolated_ap_11(const std::vector<PrPoint> & curve);

/// Greedy NMS: keeps the highest-scoring box, drops every remaining box whose IoU with a kept box
/// exceeds iou_threshold. Returns kept indices in descending score order (ties: input order);
/// stops once `max_kept` boxes are kept (the rest would all rank below them). With `groups` (one
/// per box), only a kept box of another group suppresses (e.g. one class per object, where each
/// class's detector did its own NMS already).
std::vector<std::size_t> non_maximum_suppression(
  const std::vector<Box> & boxes, const std::vector<double> & scores, double iou_threshold,
  std::size_t max_kept = std::numeric_limits<std::size_t>::max(), const std::vector<int> & groups = {});

/// Box voting after NMS: for each kept index k, the weighted mean (of the corners) of every box
/// whose IoU with box k is at least min_iou (k itself among them), weight exp((score - score of k)
/// / scale). A sliding window's best position is often off by part of the object; the windows
/// that score nearly as well around it agree on a box closer to it. Throws std::invalid_argument
/// on sizes that differ, a kept index out of range, min_iou outside [0, 1] or scale <= 0.
std::vector<Box> vote_boxes(const std::vector<Box> & boxes, const std::vector<double> & scores,
  const std::vector<std::size_t> & kept, double min_iou, double scale);

}  // namespace mantis::detection
