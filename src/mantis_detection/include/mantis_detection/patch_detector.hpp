// Sliding-window patch detector (STAIR paper IV): a patch dictionary per class, Gentle AdaBoost on
// patch responses, hard-negative mining, and -- for the 3-D variant -- depth channels (the fused
// depth, optionally the scanner's no-return mask) plus candidate pruning from depth before any
// patch response is looked at.
//
// Training, per class: positive windows are cut from the labelled boxes (scaled to the canonical
// window, with small seeded jitter; with truncation_copies also cut by a virtual image border),
// the dictionary is drawn from them, random negatives are drawn from the training images away from
// the objects (IoU at most negative_max_iou), Gentle Boost is trained, unused patches are
// trimmed, the detector is run on the training images and its top-scoring false positives are
// added as negatives, and the classifier is retrained.
//
// Detection: an image pyramid (scales from max_scale down to min_scale by scale_step), every
// window position at `stride` (also hanging over the left and right borders by up to
// border_overhang of the window, boxes clipped to the image), candidate pruning from depth first
// (a per-level prefilter decides most windows from integral images of sample counts -- valid,
// under / above the depths the class's metric size allows -- and min / max filters of depth,
// exactly as passes_pruning would; the rest go through passes_pruning), then response maps per
// level restricted to the surviving candidates' rows and columns, score = boosted sum
// (log-odds-like), greedy NMS over all levels.
// The levels run as parallel tasks (cv::parallel_for_, largest first); the output does not
// depend on the thread count (same input -> same detections, bit for bit).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "mantis_detection/boosting.hpp"
#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/patch_dictionary.hpp"

namespace mantis::detection
{

/// Candidate pruning from depth: a window is skipped when too few of its pixels have depth, when
/// no consistent surface is visible (too few pixels within `surface_band` of the median depth), or
/// when its metric size (pixel size x median depth / focal length) is outside the class's range.
struct DepthPruningParams
{
  bool enabled = true;
  double min_valid_fraction = 0.5;
  double surface_band = 0.15;          ///< metres around the window's median depth
  double min_surface_fraction = 0.4;
  double min_width = 0.06;             ///< metres
  double max_width = 0.18;
  double min_height = 0.06;
  double max_height = 0.18;
};

struct PatchDetectorParams
{
  std::string class_name = "mug";
  cv::Size window{24, 24};             ///< canonical window (pixels at the pyramid level)
  /// 3-D variant: depth channel in the dictionary and depth-based pruning. false = vision only
  /// (intensity + gradient). The dictionary's channel list is set from this flag and the next.
  bool use_depth = false;
  /// 3-D variant only: the no-return mask of the scanner's own depth (no_return_mask: where the
  /// laser got no return, as on laser-dark objects, whose fused depth is the MRF's fill) is a
  /// fourth dictionary channel. Training and detection then need each image's scanner depth.
  bool use_no_return = false;
  DictionaryParams dictionary;
  BoostParams boost;
  int jitter_copies = 2;               ///< extra positives per box, shifted/scaled at random
  int negatives_per_image = 30;
  int hard_negative_rounds = 1;
  int hard_negatives_per_image = 10;
  /// Random and hard negatives overlap no object box by more than this IoU (and no ignored box by
  /// more than 0.3). Above 0.3, badly placed windows on an object (a part, or too much context)
  /// become negatives, so the score peaks where the window fits the object.
  double negative_max_iou = 0.3;
  /// Hard-negative mining runs the detector on at most this many training images (evenly spaced
  /// through the list; 0 = all).
  int max_mining_images = 0;
  int stride = 2;                      ///< pixels at each pyramid level
  /// Windows also hang over the left and right image borders by up to this fraction of their
  /// width (rounded down to the stride): objects the image cuts off at its sides are found. Their
  /// patches outside the image respond 0, and their boxes are reported clipped to the image.
  /// [0, 0.5]; 0 = windows inside the image only. Trained with truncation_copies > 0.
  double border_overhang = 0.0;
  /// Extra positives per object box cut by a virtual image border: a random side, and a random
  /// fraction in [border_overhang / 4, border_overhang] of the window outside the image (the
  /// training window's patches there respond 0, as an overhanging window's do at detection).
  int truncation_copies = 0;
  double max_scale = 1.0;              ///< first pyramid level = image resized by this factor
  double min_scale = 0.7;
  double scale_step = 1.15;
  double nms_iou = 0.3;
  double score_threshold = -1.0;       ///< windows scoring at or below are dropped
  int max_detections = 50;             ///< per image, after NMS
  /// Box voting after NMS (vote_boxes): each kept detection's box becomes the weighted mean of the
  /// boxes of the windows above score_threshold (every pyramid level) that overlap it with IoU >=
  /// box_vote_iou, weight exp((score - kept score) / box_vote_scale); its score stays the kept
  /// window's. 0 = off; [0, 1). box_vote_scale > 0, in the boosted score's units.
  double box_vote_iou = 0.0;
  double box_vote_scale = 1.0;
  DepthPruningParams pruning;          ///< used only with use_depth
  /// Soft cascade: after the first cascade_stumps[k] stumps of the boosted classifier a window
  /// whose partial sum is at or below cascade_thresholds[k] is dropped, before the response maps
  /// of the dictionary entries that only later stumps read are computed for it. The stumps add to
  /// one sum in one order, so a window that passes scores exactly as without the cascade.
  /// Checkpoints strictly increasing and >= 1; the thresholds are set by training, which keeps
  /// the checkpoints before the last stump only (with_params keeps the trained ones). Empty = no
  /// cascade; checkpoints without thresholds (before training) cascade nothing.
  std::vector<int> cascade_stumps;
  std::vector<double> cascade_thresholds;
  /// Training only: each checkpoint's threshold lets through this fraction of the training
  /// positives that passed the checkpoints before it (their partial sums after the final
  /// boosting). (0, 1].
  double cascade_keep = 0.99;
  std::uint64_t seed = 1;
};

/// Throws std::invalid_argument naming the bad field.
void validate(const PatchDetectorParams & params);

struct TrainingImage
{
  cv::Mat image;               ///< CV_8UC1 or CV_8UC3
  cv::Mat depth;               ///< CV_32FC1 metres (required for the 3-D variant)
  double fx = 0.0;             ///< focal lengths in pixels (required for depth pruning)
  double fy = 0.0;
  std::vector<Box> objects;    ///< boxes of the detector's class
  /// Boxes that are neither positives nor negatives (e.g. the class's labels of another aspect
  /// group, truncated or difficult ones): no random or hard negative overlaps them (IoU > 0.3).
  std::vector<Box> ignore;
  cv::Mat scanner_depth;       ///< CV_32FC1 metres, the scanner's own (required with use_no_return)
};

struct TrainingReport
{
  int positives = 0;
  int negatives = 0;           ///< random negatives
  int hard_negatives = 0;
  int initial_patches = 0;
  int final_patches = 0;
  std::vector<double> loss;    ///< training loss of the final boosting run
};

struct DetectionStats
{
  long long windows = 0;       ///< windows in the pyramid
  long long pruned = 0;        ///< skipped by depth pruning
  long long scored = 0;
  long long cascade_rejected = 0;  ///< of the scored, dropped at a cascade checkpoint
};

/// Pyramid levels of a detector: scale_step^-k for the integers k whose level lies within half a
/// step of [min_scale, max_scale] (largest first, at least one). Levels on one grid let detectors
/// with the same scale_step share them (PyramidCache).
std::vector<double> pyramid_scales(const PatchDetectorParams & params);

/// The pyramid levels of one image pair and their channel preparations (resized images, channel
/// images, integral images, depth medians), shared by every PatchDetector::detect call given it:
/// detectors with the same scale_step (the aspect sub-models and classes of a ModelSet) compute a
/// level's preparations once; the no-return mask is added to a level when the first detector
/// that reads it comes. For one image (and depth, and scanner depth) only: detect throws
/// std::invalid_argument for another. Thread-safe; the images must outlive the cache.
class PyramidCache
{
public:
  PyramidCache();
  ~PyramidCache();
  PyramidCache(const PyramidCache &) = delete;
  PyramidCache & operator=(const PyramidCache &) = delete;

  struct Level;
  struct Impl;

private:
  friend class PatchDetector;
  std::unique_ptr<Impl> impl_;
};

class PatchDetector
{
public:
  PatchDetector() = default;

  static PatchDetector train(const std::vector<TrainingImage> & images,
    const PatchDetectorParams & params, TrainingReport * report = nullptr);

  /// Detections (class = params.class_name, image_id = 0) in original image pixels, best first.
  /// `depth` may be empty only for the vision-only variant. `cache` (optional): levels shared
  /// with other detectors on the same image (the detections are the same with or without).
  /// `scanner_depth` (CV_32FC1 of the image's size) is needed only with use_no_return.
  std::vector<Detection> detect(const cv::Mat & image, const cv::Mat & depth, const cv::Mat & scanner_depth,
    double fx, double fy, DetectionStats * stats = nullptr, PyramidCache * cache = nullptr) const;
  /// detect without a scanner depth (a detector without use_no_return).
  std::vector<Detection> detect(const cv::Mat & image, const cv::Mat & depth, double fx, double fy,
    DetectionStats * stats = nullptr, PyramidCache * cache = nullptr) const;

  /// Boosted score of the window `box` (original pixels), computed on a crop as in training.
  /// A colour image is converted to grey whole on every call: scoring many windows of one image,
  /// pass it grey (as ModelSet::detect does). `scanner_depth`: as for detect.
  double score_window(const cv::Mat & image, const cv::Mat & depth, const Box & box,
    const cv::Mat & scanner_depth = cv::Mat()) const;

  /// Copy of a trained detector with new detection-time parameters (stride, pyramid scales, NMS,
  /// score threshold, max_detections, pruning, border_overhang). Training-time fields (class,
  /// window, use_depth, use_no_return) must match; throws std::invalid_argument otherwise. The
  /// dictionary, stumps and cascade stay the trained ones.
  static PatchDetector with_params(const PatchDetector & trained, const PatchDetectorParams & params);

  /// Model file (YAML): detection parameters, dictionary (channel, offset, template values) and
  /// the boosted stumps. from_yaml throws std::invalid_argument naming the missing or bad field.
  std::string to_yaml() const;
  static PatchDetector from_yaml(const std::string & text);

  const PatchDictionary & dictionary() const { return dict_; }
  const BoostedClassifier & classifier() const { return classifier_; }
  const PatchDetectorParams & params() const { return params_; }

  /// Whether a window passes depth pruning (always true without use_depth or pruning disabled).
  /// `depth` at the level's resolution, `scale` = level size / original size.
  bool passes_pruning(const cv::Mat & depth, cv::Rect window, double scale, double fx, double fy) const;

private:
  /// detect, and (into `windows`, parallel to the detections) each detection's whole window as
  /// scored (not voted), which hangs over the image border where the detection's box was clipped.
  std::vector<Detection> detect(const cv::Mat & image, const cv::Mat & depth, const cv::Mat & scanner_depth,
    double fx, double fy, DetectionStats * stats, PyramidCache * cache, std::vector<Box> * windows) const;

  PatchDetectorParams params_;
  PatchDictionary dict_;
  BoostedClassifier classifier_;
};

}  // namespace mantis::detection
