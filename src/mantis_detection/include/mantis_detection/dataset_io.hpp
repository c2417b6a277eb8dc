// Reading and writing detection datasets in the JSON layout of DATASET_FORMAT.md (COCO-style
// boxes [x, y, w, h]).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "mantis_detection/evaluation.hpp"

namespace mantis::detection
{

struct GroundTruthFile
{
  std::vector<int> image_ids;           ///< from "images" (may be empty when absent)
  std::vector<GroundTruth> annotations;
};

/// Annotations whose occlusion exceeds `max_occlusion`, or that carry "difficult": true, are
/// marked difficult (ignored by the evaluation). Throws std::invalid_argument naming the file,
/// the entry and the field on malformed input.
GroundTruthFile load_ground_truth(const std::string & path, double max_occlusion = 1.0);

/// Accepts a top-level list of detections or an object with a "detections" list.
std::vector<Detection> load_detections(const std::string & path);

/// JSON text {"detections": [...]} in the same layout.
std::string detections_to_json(const std::vector<Detection> & detections);

/// {"classes": {"<class>": {"<name>": {"ap": x, "max_f1": x, ...}}}}
std::string evaluation_to_json(const std::map<std::string, ClassEvaluation> & results,
  const std::string & detector_name);

/// Several detectors (in the given order) in one object:
/// {"classes": {"<class>": {"<detector>": {"ap": x, "max_f1": x, ...}, ...}}}
std::string evaluations_to_json(
  const std::vector<std::pair<std::string, std::map<std::string, ClassEvaluation>>> & per_detector);

}  // namespace mantis::detection
