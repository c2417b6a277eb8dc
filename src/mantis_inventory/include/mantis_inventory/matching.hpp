// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INVENTORY__MATCHING_HPP_
#define MANTIS_INVENTORY__MATCHING_HPP_

/// @file
/// Scoring a desk survey as the STAIR paper's inventory experiment: per scan, detections are
/// matched to the ground-truth boxes of that view (same class, intersection over union above
/// 0.5, greedy by descending probability); a second detection of an already found object is an
/// error (duplicate), as is a detection matching nothing. Ground truth that is not `counted`
/// (too small or too occluded, the dataset's "difficult") is neither a miss nor, when matched,
/// an error. The table per class: COUNT (counted ground truth in the scanned views), HIT,
/// ERROR (false positives), RECALL = HIT / COUNT, PRECISION = HIT / (HIT + ERROR).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mantis_detection/evaluation.hpp"

namespace mantis_inventory
{

/// Axis-aligned box in pixels (COCO layout) and its intersection over union: the detection
/// library's, so the survey scores boxes exactly as `mantis detect eval` does.
using mantis::detection::Box;
using mantis::detection::iou;

/// A ground-truth object seen in one scan (evaluation data from the simulator).
struct TruthObject
{
  std::string object_id;
  std::string class_name;
  Box box;
  double visible_fraction = 1.0;  ///< 1 - occlusion
  bool counted = true;            ///< false: ignored (too small / occluded)
  Eigen::Vector3d p_map = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// One detection of one scan.
struct DetectedObject
{
  std::string class_name;
  Box box;
  double probability = 0.0;
  bool has_position = false;      ///< p_map and size are set (depth inside the box)
  Eigen::Vector3d p_map = Eigen::Vector3d::Zero();  ///< object centre in the map frame [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();   ///< extent in the camera frame [m]
};

enum class Outcome
{
  kHit,            ///< first match of a counted ground-truth object
  kDuplicate,      ///< matches an object already found: an error
  kFalsePositive,  ///< matches no object of its class: an error
  kIgnored,        ///< matches a not-counted object: neither hit nor error
};

const char * to_string(Outcome o);

struct DetectionOutcome
{
  Outcome outcome = Outcome::kFalsePositive;
  int truth = -1;     ///< index of the matched ground truth (-1 for a false positive)
  double iou = 0.0;
};

struct ScanMatch
{
  std::vector<DetectionOutcome> detections;  ///< one per detection, in input order
  std::vector<int> truth_found_by;           ///< per ground truth: detection index, -1 = missed
};

struct MatchParams
{
  double iou_threshold = 0.5;  ///< a match needs IoU strictly greater than this
  void validate() const;       ///< throws std::invalid_argument
};

/// Matches the detections of one scan to its ground truth (see the file comment).
ScanMatch match_scan(const std::vector<DetectedObject> & detections,
  const std::vector<TruthObject> & truth, const MatchParams & params = {});

/// One row of the survey table. recall / precision are NaN when their denominator is 0.
struct ClassRow
{
  std::string class_name;
  int count = 0;
  int hit = 0;
  int error = 0;
  double recall = 0.0;
  double precision = 0.0;
};

/// Input of the table for one scan: its detections, ground truth and their match.
struct ScoredScan
{
  const std::vector<DetectedObject> * detections = nullptr;
  const std::vector<TruthObject> * truth = nullptr;
  const ScanMatch * match = nullptr;
};

/// Rows for `classes` in that order (a class with no data gets a zero row).
std::vector<ClassRow> survey_table(const std::vector<ScoredScan> & scans,
  const std::vector<std::string> & classes);

/// The table as text, titled, e.g.
///   3-D detector (combined)  COUNT   HIT  ERROR  RECALL  PRECISION
///   mug                          4     3      0    0.75       1.00
std::string format_table(const std::string & title, const std::vector<ClassRow> & rows);

}  // namespace mantis_inventory

#endif  // MANTIS_INVENTORY__MATCHING_HPP_
