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
// and one YAML file per (class, detector); a patch detector's file holds one or more aspect
// sub-models (DATASET_FORMAT.md, format 2; format 1 files still load). Detector names are those
// of `mantis detect eval`:
//   patch_2d     patch dictionary + Gentle Boost on intensity and gradient (vision only)
//   patch_3d     the same with the depth channel and depth-based candidate pruning
//   features_3d  3-D features of each patch_2d candidate window, logistic regression
//   combined     patch_3d's detections rescored by logistic regression on their patch_3d log-odds
//                and 3-D features (ModelTrainingParams::combined_candidates; older model files and
//                combined_candidates = "patch_2d" take patch_2d candidates: patch_2d log-odds, the
//                window's patch_3d log-odds and the 3-D features)
#pragma once

#include <cstdint>
#include <functional>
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
  /// The scanner's own depth on the image raster (CV_32FC1 metres, NaN or <= 0 = no laser
  /// return), for the return features of features_3d / combined models trained with them and the
  /// no-return channel of patch_3d's dictionaries (ModelSet::needs_scanner_depth); empty = not
  /// given.
  cv::Mat scanner_depth;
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

/// Aspect groups of a class's training boxes (aspect = height / width). A class whose boxes lie at
/// any yaw (staplers: 0.5 .. 1.9) gets one patch detector per group, each with its own window
/// shape; a class whose aspects are tight keeps one.
struct AspectClusteringParams
{
  int max_clusters = 3;            ///< 1 = always one group
  /// Groups wanted: ceil(log(p90 / p10) / log(max_spread)) of the aspects' 10th / 90th
  /// percentiles (so a spread below max_spread keeps one group), at most max_clusters. 1.25
  /// splits mugs (box with or without the handle) and cups (tilt) in two: a window of one fixed
  /// aspect placed itself on the mug's body and missed the IoU 0.5 of boxes with the handle.
  double max_spread = 1.25;
  /// Fewer groups while some group would hold fewer boxes than this.
  int min_cluster_size = 12;
  /// Training (ModelSet::train): a box also trains the sub-model of another group whose window
  /// aspect is within this factor of its own aspect (1 = each box trains its own group only).
  double share_factor = 1.0;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

struct AspectClusters
{
  std::vector<double> centres;     ///< median aspect of each group, ascending
  std::vector<int> assignment;     ///< group of each input aspect (index into centres)
};

/// 1-D k-means on log aspect (deterministic: centres start at the quantiles (j + 0.5) / k, then
/// alternate assignment and mean until nothing changes). Throws std::invalid_argument for an
/// empty list or a non-positive aspect.
AspectClusters cluster_aspects(const std::vector<double> & aspects, const AspectClusteringParams & params);

/// Greedy non-maximum suppression across classes: most probable first (ties: the earlier), a
/// detection is dropped when it overlaps an already kept detection of another class by IoU >
/// `iou_threshold`. The rest keep their order.
std::vector<ClassDetection> suppress_across_classes(const std::vector<ClassDetection> & detections,
  double iou_threshold);

/// Merges one class's detections from several sub-models (scores already comparable, e.g. each
/// sub-model's calibrated log-odds): one greedy NMS (IoU > nms_iou suppressed) over all of them,
/// best first, at most max_detections.
std::vector<ClassDetection> merge_detections(const std::vector<ClassDetection> & detections, double nms_iou,
  int max_detections);

/// Training of a model set (`mantis detect train`): per class, the positive boxes are grouped by
/// aspect (cluster_aspects); per group, a patch_2d and a patch_3d sub-model are trained whose
/// window follows the group's median box aspect, pyramid scales its box-width range and depth
/// pruning its metric-size range (all measured on the group's training labels). Each sub-model
/// gets a logistic calibration of its score; detection runs every sub-model and merges their
/// calibrated detections with one NMS per class (merge_detections). features_3d / combined
/// rescore the merged patch_2d candidates; with cross_fit_folds >= 2 their logistic models and
/// the sub-models' calibrations are fitted on out-of-fold scores (patch_2d / patch_3d sub-models
/// trained on the other folds of the training scenes), not on scores of scenes the detector was
/// trained on.
struct ModelTrainingParams
{
  std::vector<std::string> classes{"mug", "cup", "stapler"};
  std::uint64_t seed = 1;
  AspectClusteringParams aspect_clusters;
  /// Folds of the cross-fitting of the patch calibrations, features_3d and combined (0 or 1 = fit
  /// on the training scenes' own scores; also off with fewer than 2 training scenes per fold).
  /// Scene i is in fold i mod folds; each fold's candidates come from patch_2d sub-models trained
  /// on the other folds (mining on max_mining_scenes * (folds - 1) / folds scenes).
  int cross_fit_folds = 2;
  /// Where combined's candidate windows come from: "patch_3d" (its detections, each rescored from
  /// [patch_3d score, 3-D features]) or "patch_2d" (its candidates, rescored from the patch_2d
  /// score, optionally the window's patch_3d score, and the 3-D features).
  std::string combined_candidates = "patch_3d";
  /// With patch_3d candidates: the sub-models' detections that combined rescores are taken with
  /// this NMS IoU instead of patch_3d's own (nms_iou 0.3), at most combined_candidate_max per
  /// sub-model, so a box at another scale or shift over the same object is rescored too (its
  /// metric size and support tell which fits); the rescored boxes then go through patch_3d's NMS.
  /// 0 = patch_3d's own detections.
  double combined_candidate_nms = 0.6;
  int combined_candidate_max = 150;
  /// With patch_2d candidates: combined's logistic model also takes each candidate window's
  /// patch_3d score (the best calibrated log-odds of the patch_3d sub-models on the window);
  /// false = patch_2d score and 3-D features only.
  bool combined_uses_patch_3d = true;
  /// features_3d and combined also take the square of each standardised 3-D feature
  /// (LogisticParams::squared_from), so a band of metric size or height is learnable; false =
  /// linear in the features.
  bool squared_3d_features = true;
  /// features_3d and combined also take the return features (compute_return_features: where the
  /// scanner got no laser return in and around the window) when every training scene has its
  /// scanner depth; false = never.
  bool return_features = true;
  /// With the return features: combined's boxes are moved towards the no-return region they lie
  /// on (refine_box_from_returns) for a class whose patch_3d detections on the calibration scenes
  /// get a higher AP so; false = never.
  bool refine_boxes_from_returns = true;
  /// patch_3d's dictionaries also draw patches from the no-return mask of the scanner depth
  /// (PatchDetectorParams::use_no_return: the silhouettes of laser-dark objects; a third more
  /// patches) for a laser-dark class -- the median of its training boxes has no return on more
  /// than half its central half -- when every training scene has its scanner depth. Off by
  /// default: on bench_office_150 it raised the stapler's combined AP for both seeds tried (+0.03,
  /// +0.04), on general_office_50, where fewer staplers are laser-dark, it lowered it for one
  /// (-0.07; the other +0.06).
  bool no_return_channel = false;
  int window_area = 576;               ///< canonical window area (pixels), 24 x 24 for a square class
  /// Initial dictionary per sub-model and boosting rounds (each round's stump reads one patch;
  /// the unused are trimmed). 240 / 240 instead of 80 / 80, with the cascade below (bench_office_150,
  /// combined AP / max F1): mug 0.803 / 0.813 -> 0.871 / 0.858, cup 0.883 / 0.901 -> 0.902 / 0.929,
  /// stapler 0.316 / 0.386 -> 0.432 / 0.477, in about the same detection time.
  int num_patches = 240;
  int boost_rounds = 240;
  int jitter_copies = 2;
  /// Windows hang over the left and right image borders by up to this fraction of their width
  /// (PatchDetectorParams::border_overhang; objects cut off by the image's sides), trained with
  /// truncation_copies extra positives per box cut by a virtual border. 0 = windows inside the
  /// image only.
  double border_overhang = 0.5;
  int truncation_copies = 1;
  int negatives_per_image = 20;
  int hard_negative_rounds = 1;
  int hard_negatives_per_image = 8;
  /// PatchDetectorParams::negative_max_iou: windows on part of a positive or with too much context
  /// (IoU 0.3 .. 0.45) are negatives. 0.45 instead of 0.3 (both with border_overhang):
  /// bench_office_150 AP patch_3d / combined mug +0.004 / +0.015, cup +0.036 / +0.078, stapler
  /// +0.002 / +0.004.
  double negative_max_iou = 0.45;
  /// Hard-negative mining and calibration look at most at this many training scenes (evenly
  /// spaced; 0 = all): they run the detectors on whole scenes, the bulk of the training time.
  int max_mining_scenes = 40;
  int max_calibration_scenes = 60;
  int stride = 2;
  /// Soft cascade of the patch detectors (PatchDetectorParams::cascade_stumps / cascade_keep):
  /// after each checkpoint's number of stumps, a window whose partial sum is below what
  /// cascade_keep of the training positives still in reach is dropped before the patches only
  /// later stumps read are computed for it. Empty = no cascade.
  std::vector<int> cascade_stumps{10, 30, 80};
  double cascade_keep = 0.99;
  /// Box voting of the patch detectors (PatchDetectorParams::box_vote_iou / box_vote_scale):
  /// each detection's box is the score-weighted mean of the windows overlapping it by this IoU.
  /// 0 = off.
  double box_vote_iou = 0.4;
  double box_vote_scale = 3.0;
  /// Pyramid step of the detectors (pyramid_scales; one step for all, so ModelSet::detect shares
  /// the levels between sub-models and classes). 1.26 instead of 1.19: a fifth less time per scene
  /// for about 0.01 max F1 on bench_office_150.
  double scale_step = 1.26;
  /// Candidates per image from patch_2d for features_3d / combined with patch_2d candidates (and
  /// for calibration); patch_3d candidates are all of patch_3d's detections.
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
  int positives = 0;                   ///< training windows (with jitter), all sub-models
  double seconds = 0.0;
  int patches_2d = 0;                  ///< all sub-models
  int patches_3d = 0;
  std::vector<double> sub_model_aspects;  ///< window aspect (h / w) of each sub-model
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
  /// Whether `detector` ("" = any detector) reads SceneInput::scanner_depth for some class (its
  /// features_3d or combined model takes the return features, or its patch_3d sub-models -- and
  /// so a combined model that rescores them -- the no-return channel).
  bool needs_scanner_depth(const std::string & detector = "") const;

  /// Detections of every class by `detector`, best first within each class. One object gets one
  /// class: a detection overlapping a more probable kept detection of another class by IoU >
  /// `cross_class_iou` is dropped (suppress_across_classes; mugs and paper cups both look like
  /// cylinders, each detector fires on the other class with a lower calibrated probability);
  /// 1 keeps every class's detections. Throws std::invalid_argument for an unknown detector name, a cross_class_iou
  /// outside [0, 1] or an input of the wrong type / size.
  std::vector<ClassDetection> detect(const SceneInput & scene, const std::string & detector,
    double cross_class_iou = kCrossClassIou) const;
  static constexpr double kCrossClassIou = 0.5;

  /// The detector names, in the order above.
  static const std::vector<std::string> & detector_names();

  /// Called with a one-line description of each training stage as it starts (e.g. "stapler:
  /// patch_3d sub-models on 450 scenes"), for progress output.
  using TrainingProgress = std::function<void(const std::string & stage)>;

  /// Trains every detector of every class on `scenes` (image, depth, intrinsics, planes, labels).
  /// Throws std::invalid_argument when a class has no usable label or a scene lacks depth.
  static ModelSet train(const std::vector<SceneRecord> & scenes, const ModelTrainingParams & params,
    std::vector<ClassTrainingLog> * log = nullptr, const TrainingProgress & progress = {});

  /// Writes `dir`/manifest.yaml and one YAML file per (class, detector) (dir is created).
  void save(const std::string & dir) const;

  const ModelManifest & manifest() const;
  ModelManifest & manifest();

  struct Impl;

private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mantis::detection
