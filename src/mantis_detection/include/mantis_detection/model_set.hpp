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

#include <cstdint>
#include <map>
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

struct SceneRecord;  // scene_dataset.hpp

/// Training of a model set (`mantis detect train`): per class, the patch detectors' window follows
/// the class's median box aspect, the pyramid scales its box-width range and the depth pruning its
/// metric-size range (all measured on the training labels).
struct ModelTrainingParams
{
  std::vector<std::string> classes{"mug", "cup", "stapler"};
  std::uint64_t seed = 1;
  int window_area = 576;               ///< canonical window area (pixels), 24 x 24 for a square class
  int num_patches = 80;
  int boost_rounds = 80;
  int jitter_copies = 2;
  int negatives_per_image = 20;
  int hard_negative_rounds = 1;
  int hard_negatives_per_image = 8;
  /// Hard-negative mining and calibration look at most at this many training scenes (evenly
  /// spaced; 0 = all): they run the detectors on whole scenes, the bulk of the training time.
  int max_mining_scenes = 40;
  int max_calibration_scenes = 60;
  int stride = 2;
  double scale_step = 1.19;
  /// Candidates per image from patch_2d for features_3d / combined (and for calibration).
  int candidates_per_image = 40;
  /// Training windows: labels that are difficult or truncated are not used as positives.
  bool skip_truncated = true;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// One evaluation figure recorded in the manifest.
struct ManifestFigure
{
  std::string class_name;
  std::string detector;
  double ap = 0.0;
  double max_f1 = 0.0;
};

/// Provenance of a model directory (manifest.yaml).
struct ModelManifest
{
  std::string command;                 ///< the training command line
  std::uint64_t seed = 0;
  std::string dataset;                 ///< training dataset folder as given
  std::string dataset_definition;      ///< its definition name (e.g. bench_office_150) or ""
  int training_scenes = 0;
  /// Evaluation figures and the scene set they were measured on (a dataset definition's
  /// parameters with explicit seed / scene count), so a test can regenerate it.
  std::string figures_scene_set;       ///< e.g. "definition bench_office_150, seed 9900, 4 scenes"
  std::string figures_definition_file; ///< definition YAML the scene set's generator settings come from
  std::uint64_t figures_seed = 0;
  int figures_scenes = 0;
  int figures_frames = 0;
  int figures_world_offices = 0;
  std::vector<ManifestFigure> figures;
  std::map<std::string, double> training_seconds;  ///< per class
};

/// Timings and counts of one training run, per class.
struct ClassTrainingLog
{
  std::string class_name;
  int positives = 0;
  double seconds = 0.0;
  int patches_2d = 0;
  int patches_3d = 0;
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

  /// The detector names, in the order above.
  static const std::vector<std::string> & detector_names();

  /// Trains every detector of every class on `scenes` (image, depth, intrinsics, planes, labels).
  /// Throws std::invalid_argument when a class has no usable label or a scene lacks depth.
  static ModelSet train(const std::vector<SceneRecord> & scenes, const ModelTrainingParams & params,
    std::vector<ClassTrainingLog> * log = nullptr);

  /// Writes `dir`/manifest.yaml and one YAML file per (class, detector) (dir is created).
  void save(const std::string & dir) const;

  const ModelManifest & manifest() const;
  ModelManifest & manifest();

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis::detection
