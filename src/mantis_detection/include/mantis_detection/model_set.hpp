// A trained set of detectors for several classes, stored as a model directory, and run on one
// scene. This is what `mantis detect train` writes, what `mantis detect eval --models` scores and
// what the DetectorNode component loads.
//
//   auto models = mantis::detection::ModelSet::load("config/models");   // reads manifest.yaml
//   SceneInput scene{image, depth, intrinsics, floor, planes};
//   for (const auto & d : models.detect(scene, "combined")) { d.class_name, d.box, d.probability }
//
// Model directory layout: `manifest.yaml` (format version, classes, for each class and detector
// the model file name, plus provenance: command, seed, dataset definition, evaluation figures)
// and one YAML file per (class, detector). Detector names are those of `mantis detect eval`:
//   patch_2d     patch dictionary + Gentle Boost on intensity and gradient (vision only)
//   patch_3d     the same with the depth channel and depth-based candidate pruning
//   features_3d  3-D features of each patch_2d candidate window, logistic regression
//   combined     patch_2d log-odds combined with the 3-D features by logistic regression
#pragma once

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/features3d.hpp"

namespace mantis::detection
{

/// A model directory or file that is missing or malformed; what() names the file and the field.
class ModelFileError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// One scene as the detectors see it, in the camera optical frame.
struct SceneInput
{
  cv::Mat image;                    ///< CV_8UC3 (RGB order) or CV_8UC1
  cv::Mat depth;                    ///< CV_32FC1 metres on the image raster, NaN = none
  CameraIntrinsics intrinsics;
  std::optional<Plane> floor;       ///< the floor plane when one was found
  std::vector<Plane> planes;        ///< dominant planes (support candidates), floor included
};

/// One detection after non-maximum suppression.
struct ClassDetection
{
  std::string class_name;
  Box box;                          ///< pixels, COCO layout
  double probability = 0.0;         ///< calibrated P(object | window) in [0, 1]
  double score = 0.0;               ///< the detector's raw score (log-odds-like), for ranking
};

class ModelSet
{
public:
  ModelSet();
  ~ModelSet();
  ModelSet(ModelSet &&) noexcept;
  ModelSet & operator=(ModelSet &&) noexcept;

  /// Loads `dir`/manifest.yaml and every model file it names; throws ModelFileError.
  static ModelSet load(const std::string & dir);

  std::vector<std::string> classes() const;
  /// Whether every class has a model for `detector` (one of the names above).
  bool has(const std::string & detector) const;

  /// Detections of every class by `detector`, best first within each class. Throws
  /// std::invalid_argument for an unknown detector name or an input of the wrong type / size.
  std::vector<ClassDetection> detect(const SceneInput & scene, const std::string & detector) const;

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis::detection
