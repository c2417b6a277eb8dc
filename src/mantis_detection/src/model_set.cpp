#include "mantis_detection/model_set.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "mantis_detection/patch_detector.hpp"
#include "mantis_detection/scene_dataset.hpp"

#include "file_io.hpp"

namespace mantis::detection
{

namespace
{

namespace fs = std::filesystem;

// Format 2: patch models hold a list of aspect sub-models and scores are calibrated log-odds;
// format 1 files (one patch detector, raw boosted scores) still load.
constexpr const char * kManifestFormat = "mantis_detection_models/2";
constexpr const char * kManifestFormatV1 = "mantis_detection_models/1";
constexpr const char * kClassModelFormat = "mantis_detection_class_model/2";
constexpr const char * kClassModelFormatV1 = "mantis_detection_class_model/1";
constexpr const char * kCalibratedScore = "calibrated_log_odds";
constexpr const char * kRawScore = "raw_boosted";
/// patch_3d's no-return channel goes to a class the median of whose boxes has more than this
/// fraction of its central half without a laser return (ModelTrainingParams::no_return_channel).
constexpr double kDarkClassMedian = 0.5;

double sigmoid(double v)
{
  return 1.0 / (1.0 + std::exp(-v));
}

double percentile(std::vector<double> v, double q)
{
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
}

/// Median valid depth in `box` (NaN when none).
double median_depth(const cv::Mat & depth, const Box & box)
{
  const cv::Rect r = cv::Rect(static_cast<int>(std::floor(box.x)), static_cast<int>(std::floor(box.y)),
      static_cast<int>(std::lround(box.w)), static_cast<int>(std::lround(box.h))) &
    cv::Rect(0, 0, depth.cols, depth.rows);
  std::vector<float> v;
  for (int y = r.y; y < r.y + r.height; ++y) {
    const float * row = depth.ptr<float>(y);
    for (int x = r.x; x < r.x + r.width; ++x) {
      if (std::isfinite(row[x]) && row[x] > 0.0f) {
        v.push_back(row[x]);
      }
    }
  }
  if (v.empty()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// The plane a window's object stands on: of the given (horizontal) planes, the nearest one
/// that the window's bottom point lies above (or at most 5 cm below).
std::optional<Plane> support_plane(const cv::Mat & depth, const Box & b, const CameraIntrinsics & k,
  const std::vector<Plane> & planes)
{
  if (planes.empty()) {
    return std::nullopt;
  }
  const Box bottom{b.x, b.y + 0.8 * b.h, b.w, 0.2 * b.h};
  const double z = median_depth(depth, bottom);
  if (!std::isfinite(z)) {
    return std::nullopt;
  }
  const Eigen::Vector3d p((b.x + b.w / 2.0 - k.cx) * z / k.fx, (b.y + b.h - k.cy) * z / k.fy, z);
  std::optional<Plane> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto & pl : planes) {
    const double d = pl.distance(p);
    if (d >= -0.05 && std::abs(d) < best_d) {
      best_d = std::abs(d);
      best = pl;
    }
  }
  return best;
}

/// One aspect sub-model of a patch detector: the detector and its score calibration.
struct SubModel
{
  PatchDetector detector;
  LogisticRegression calibration;      ///< [raw score] -> P(object)
};

/// A patch detector of one class (patch_2d or patch_3d): one or more aspect sub-models whose
/// detections are merged by one NMS on their calibrated log-odds.
struct PatchModel
{
  std::vector<SubModel> subs;
  double nms_iou = 0.3;
  int max_detections = 50;
  /// Format-1 file: one sub-model, the reported score is the raw boosted score.
  bool raw_scores = false;
};

PatchDetector candidate_detector(const PatchDetector & d2, int per_image)
{
  PatchDetectorParams p = d2.params();
  p.score_threshold = -std::numeric_limits<double>::max();
  p.max_detections = per_image;
  return PatchDetector::with_params(d2, p);
}

/// Copies of `dets` that keep more of their windows: NMS at `nms_iou`, at most `per_image`.
std::vector<PatchDetector> loose_detectors(const std::vector<PatchDetector> & dets, double nms_iou, int per_image)
{
  std::vector<PatchDetector> out;
  for (const auto & d : dets) {
    PatchDetectorParams p = d.params();
    p.nms_iou = nms_iou;
    p.max_detections = per_image;
    out.push_back(PatchDetector::with_params(d, p));
  }
  return out;
}

Eigen::VectorXd one(double v)
{
  Eigen::VectorXd x(1);
  x[0] = v;
  return x;
}

/// A sub-model's detections as ClassDetections with the model's score convention.
void append_scored(const std::string & cls, const SubModel & sub, bool raw, const std::vector<Detection> & dets,
  std::vector<ClassDetection> & out)
{
  for (const auto & x : dets) {
    const double v = sub.calibration.decision(one(x.score));
    out.push_back(ClassDetection{cls, x.box, sigmoid(v), raw ? x.score : v});
  }
}

/// Raw detections of each sub-model on one scene.
using SceneDetections = std::vector<std::vector<Detection>>;  // [sub-model]

/// `pyramid`: the scene's pyramid levels, shared by the sub-models (and the caller's other
/// detectors on the scene).
SceneDetections detect_groups(const std::vector<PatchDetector> & dets, const SceneInput & in, bool depth,
  PyramidCache & pyramid)
{
  SceneDetections out;
  for (const auto & d : dets) {
    out.push_back(d.detect(in.image, depth ? in.depth : cv::Mat(), in.scanner_depth, in.intrinsics.fx,
      in.intrinsics.fy, nullptr, &pyramid));
  }
  return out;
}

/// One scene's detections of each sub-model (`found` parallel to pm.subs), scored by their
/// sub-model's calibration and merged: the patch model's detections.
std::vector<ClassDetection> merge_sub_models(const std::string & cls, const PatchModel & pm,
  const SceneDetections & found, int max_detections, double nms_iou = -1.0)
{
  std::vector<ClassDetection> all;
  for (std::size_t j = 0; j < pm.subs.size(); ++j) {
    append_scored(cls, pm.subs[j], pm.raw_scores, found[j], all);
  }
  if (pm.subs.size() == 1) {  // already NMS'd; calibration keeps the order unless its weight is negative
    std::stable_sort(all.begin(), all.end(), [](const auto & a, const auto & b) {return a.score > b.score;});
    return all;
  }
  return merge_detections(all, nms_iou >= 0.0 ? nms_iou : pm.nms_iou, max_detections);
}

/// Runs every sub-model (`detectors` parallel to pm.subs) and merges their detections.
/// `nms_iou` < 0: the patch model's own.
std::vector<ClassDetection> run_patch_model(const std::string & cls, const PatchModel & pm,
  const std::vector<PatchDetector> & detectors, const SceneInput & s, bool depth, int max_detections,
  PyramidCache & pyramid, double nms_iou = -1.0)
{
  return merge_sub_models(cls, pm, detect_groups(detectors, s, depth, pyramid), max_detections, nms_iou);
}

std::vector<PatchDetector> detectors_of(const PatchModel & pm)
{
  std::vector<PatchDetector> out;
  for (const auto & s : pm.subs) {
    out.push_back(s.detector);
  }
  return out;
}

struct ClassModel
{
  std::string name;
  PatchModel patch_2d;
  PatchModel patch_3d;
  std::vector<PatchDetector> det_2d;      ///< patch_2d sub-models' detectors
  std::vector<PatchDetector> det_3d;
  std::vector<PatchDetector> candidates;  ///< patch_2d sub-models, detection-time params for candidates
  LogisticRegression features_3d;      ///< [3-D features]
  /// [patch_3d score, 3-D features] (combined_from_3d) or [patch_2d candidate score, (patch_3d
  /// window score,) 3-D features]; the 3-D features also squared when the file says so.
  LogisticRegression combined;
  bool combined_uses_3d = false;       ///< combined's inputs include the window's patch_3d score
  bool f3d_returns = false;            ///< features_3d's inputs end with the return features
  bool comb_returns = false;           ///< combined's inputs end with the return features
  /// combined's boxes are moved towards the no-return region they lie on (refine_box_from_returns;
  /// only with comb_returns).
  bool refine_boxes = false;
  /// combined rescores patch_3d's detections ([patch_3d score, 3-D features]) instead of
  /// patch_2d's candidates.
  bool combined_from_3d = false;
  /// With combined_from_3d: the patch_3d sub-models' detections are taken with this NMS IoU and
  /// at most comb_candidate_max each (comb_3d, empty otherwise), rescored, then NMS'd at
  /// patch_3d.nms_iou. 0 = patch_3d's own detections (det_3d).
  double comb_candidate_nms = 0.0;
  int comb_candidate_max = 0;
  std::vector<PatchDetector> comb_3d;
  int candidates_per_image = 40;
  bool has_2d = false;
  bool has_3d = false;
  bool has_f3d = false;
  bool has_comb = false;

  void prepare()
  {
    det_2d = detectors_of(patch_2d);
    det_3d = detectors_of(patch_3d);
    candidates.clear();
    for (const auto & d : det_2d) {
      candidates.push_back(candidate_detector(d, candidates_per_image));
    }
    comb_3d = comb_candidate_nms > 0.0 ? loose_detectors(det_3d, comb_candidate_nms, comb_candidate_max) :
      std::vector<PatchDetector>{};
  }
};

void check_scene(const SceneInput & s, bool need_depth, bool need_scanner_depth)
{
  if (s.image.empty() || (s.image.type() != CV_8UC3 && s.image.type() != CV_8UC1)) {
    throw std::invalid_argument("ModelSet::detect: image must be CV_8UC3 or CV_8UC1");
  }
  if (need_depth && (s.depth.type() != CV_32FC1 || s.depth.size() != s.image.size())) {
    throw std::invalid_argument("ModelSet::detect: depth must be CV_32FC1 of the image's size");
  }
  if (need_scanner_depth && (s.scanner_depth.type() != CV_32FC1 || s.scanner_depth.size() != s.image.size())) {
    throw std::invalid_argument("ModelSet::detect: the models read the scanner's depth (return features or the "
      "no-return channel): scanner_depth must be CV_32FC1 of the image's size");
  }
  if (!(s.intrinsics.fx > 0.0) || !(s.intrinsics.fy > 0.0)) {
    throw std::invalid_argument("ModelSet::detect: intrinsics need fx > 0 and fy > 0");
  }
}

/// 3-D features of a candidate window, then (with_returns) its return features.
Eigen::VectorXd window_features(const SceneInput & s, const Box & b, bool with_returns)
{
  const Eigen::VectorXd f =
    compute_features3d(s.depth, b, s.intrinsics, s.floor, support_plane(s.depth, b, s.intrinsics, s.planes));
  if (!with_returns) {
    return f;
  }
  Eigen::VectorXd out(f.size() + kNumReturnFeatures);
  out << f, compute_return_features(s.scanner_depth, b);
  return out;
}

/// patch_3d score of a window: the best calibrated log-odds of the sub-models (`detectors`
/// parallel to pm.subs) on the window's crop (no pruning).
double window_score_3d(const PatchModel & pm, const std::vector<PatchDetector> & detectors, const SceneInput & s,
  const Box & b)
{
  double best = -std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < pm.subs.size(); ++g) {
    const double raw = detectors[g].score_window(s.image, s.depth, b, s.scanner_depth);
    best = std::max(best, pm.subs[g].calibration.decision(one(raw)));
  }
  return best;
}

/// [patch_2d score, patch_3d score, 3-D features...], combined's row when it uses patch_3d.
Eigen::VectorXd combined_row(double score_2d, double score_3d, const Eigen::VectorXd & f)
{
  Eigen::VectorXd x(f.size() + 2);
  x[0] = score_2d;
  x[1] = score_3d;
  x.tail(f.size()) = f;
  return x;
}

/// `ds` (one class, one scene) with each box moved towards its no-return region
/// (refine_box_from_returns), then NMS again (boxes moved onto one object become duplicates).
std::vector<ClassDetection> refined_boxes(std::vector<ClassDetection> ds, const cv::Mat & scanner_depth,
  double nms_iou)
{
  if (ds.empty()) {
    return ds;
  }
  for (auto & d : ds) {
    d.box = refine_box_from_returns(scanner_depth, d.box);
  }
  return merge_detections(ds, nms_iou, static_cast<int>(ds.size()));
}

/// Scores of candidate windows by a 3-D logistic model.
std::vector<ClassDetection> rescore(const ClassModel & m, const SceneInput & s, bool with_2d, PyramidCache & pyramid)
{
  const bool from_3d = with_2d && m.combined_from_3d;
  const bool loose = from_3d && m.comb_candidate_nms > 0.0;
  const auto cands = !from_3d ?
    run_patch_model(m.name, m.patch_2d, m.candidates, s, false, m.candidates_per_image, pyramid) : loose ?
    run_patch_model(m.name, m.patch_3d, m.comb_3d, s, true, m.comb_candidate_max, pyramid, m.comb_candidate_nms) :
    run_patch_model(m.name, m.patch_3d, m.det_3d, s, true, m.patch_3d.max_detections, pyramid);
  std::vector<ClassDetection> out(cands.size());
  std::vector<std::exception_ptr> failed(cands.size());
  // Candidates are scored independently (features, and for patch_2d candidates the patch_3d score
  // on each crop).
  cv::parallel_for_(cv::Range(0, static_cast<int>(cands.size())), [&](const cv::Range & range) {
    for (int i = range.start; i < range.end; ++i) {
      try {
        const auto & c = cands[static_cast<std::size_t>(i)];
        const auto f = window_features(s, c.box, with_2d ? m.comb_returns : m.f3d_returns);
        double v = 0.0;
        if (!with_2d) {
          v = m.features_3d.decision(f);
        } else if (m.combined_uses_3d) {  // never with patch_3d candidates (train and load ensure it)
          v = m.combined.decision(combined_row(c.score, window_score_3d(m.patch_3d, m.det_3d, s, c.box), f));
        } else {
          v = m.combined.decision(combine_features(c.score, f));
        }
        out[static_cast<std::size_t>(i)] = ClassDetection{m.name, c.box, sigmoid(v), v};
      } catch (...) {
        failed[static_cast<std::size_t>(i)] = std::current_exception();
      }
    }
  });
  for (const auto & e : failed) {
    if (e) {
      std::rethrow_exception(e);
    }
  }
  std::sort(out.begin(), out.end(), [](const auto & a, const auto & b) {return a.score > b.score;});
  if (with_2d && m.refine_boxes) {
    out = refined_boxes(std::move(out), s.scanner_depth, from_3d ? m.patch_3d.nms_iou : m.patch_2d.nms_iou);
  } else if (loose) {  // the rescored candidates overlap: patch_3d's own NMS picks among them
    out = merge_detections(out, m.patch_3d.nms_iou, m.patch_3d.max_detections);
  }
  if (loose && static_cast<int>(out.size()) > m.patch_3d.max_detections) {
    out.resize(static_cast<std::size_t>(m.patch_3d.max_detections));
  }
  return out;
}

std::string read_text(const std::string & path)
{
  std::ifstream f(path);
  if (!f) {
    throw ModelFileError("cannot open model file '" + path + "'");
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

bool matches_any(const Box & b, const std::vector<Box> & gt)
{
  for (const auto & g : gt) {
    if (iou(b, g) > 0.5) {
      return true;
    }
  }
  return false;
}

}  // namespace

void AspectClusteringParams::validate() const
{
  if (max_clusters < 1) {
    throw std::invalid_argument("AspectClusteringParams.max_clusters must be >= 1");
  }
  if (!(max_spread > 1.0)) {
    throw std::invalid_argument("AspectClusteringParams.max_spread must be > 1");
  }
  if (min_cluster_size < 1) {
    throw std::invalid_argument("AspectClusteringParams.min_cluster_size must be >= 1");
  }
  if (!(share_factor >= 1.0)) {
    throw std::invalid_argument("AspectClusteringParams.share_factor must be >= 1");
  }
}

AspectClusters cluster_aspects(const std::vector<double> & aspects, const AspectClusteringParams & params)
{
  params.validate();
  if (aspects.empty()) {
    throw std::invalid_argument("cluster_aspects: no aspects");
  }
  std::vector<double> v;
  for (std::size_t i = 0; i < aspects.size(); ++i) {
    if (!(aspects[i] > 0.0) || !std::isfinite(aspects[i])) {
      throw std::invalid_argument("cluster_aspects: aspect " + std::to_string(i) + " is not a positive number");
    }
    v.push_back(std::log(aspects[i]));
  }
  const double spread = percentile(v, 0.9) - percentile(v, 0.1);
  int k = std::max(1, static_cast<int>(std::ceil(spread / std::log(params.max_spread) - 1e-9)));
  k = std::min({k, params.max_clusters, std::max(1, static_cast<int>(v.size()) / params.min_cluster_size)});
  for (;; --k) {
    std::vector<double> c;
    for (int j = 0; j < k; ++j) {
      c.push_back(percentile(v, (j + 0.5) / k));
    }
    std::vector<int> a(v.size(), -1);
    for (int it = 0; it < 1000; ++it) {
      bool changed = false;
      for (std::size_t i = 0; i < v.size(); ++i) {
        int best = 0;
        for (int j = 1; j < k; ++j) {
          if (std::abs(v[i] - c[static_cast<std::size_t>(j)]) < std::abs(v[i] - c[static_cast<std::size_t>(best)])) {
            best = j;
          }
        }
        changed = changed || a[i] != best;
        a[i] = best;
      }
      if (!changed) {
        break;
      }
      std::vector<double> sum(static_cast<std::size_t>(k), 0.0);
      std::vector<int> n(static_cast<std::size_t>(k), 0);
      for (std::size_t i = 0; i < v.size(); ++i) {
        sum[static_cast<std::size_t>(a[i])] += v[i];
        ++n[static_cast<std::size_t>(a[i])];
      }
      for (int j = 0; j < k; ++j) {
        if (n[static_cast<std::size_t>(j)] > 0) {
          c[static_cast<std::size_t>(j)] = sum[static_cast<std::size_t>(j)] / n[static_cast<std::size_t>(j)];
        }
      }
    }
    std::vector<std::vector<double>> members(static_cast<std::size_t>(k));
    for (std::size_t i = 0; i < v.size(); ++i) {
      members[static_cast<std::size_t>(a[i])].push_back(aspects[i]);
    }
    const bool small = std::any_of(members.begin(), members.end(), [&](const auto & m) {
        return static_cast<int>(m.size()) < std::min(params.min_cluster_size, static_cast<int>(v.size()));
      });
    if (small && k > 1) {
      continue;
    }
    // Centres start sorted and 1-D k-means keeps their order; empty groups are dropped.
    AspectClusters out;
    std::vector<int> remap(static_cast<std::size_t>(k), -1);
    for (int j = 0; j < k; ++j) {
      if (!members[static_cast<std::size_t>(j)].empty()) {
        remap[static_cast<std::size_t>(j)] = static_cast<int>(out.centres.size());
        out.centres.push_back(percentile(members[static_cast<std::size_t>(j)], 0.5));
      }
    }
    for (const int x : a) {
      out.assignment.push_back(remap[static_cast<std::size_t>(x)]);
    }
    return out;
  }
}

std::vector<ClassDetection> merge_detections(const std::vector<ClassDetection> & detections, double nms_iou,
  int max_detections)
{
  if (!(nms_iou >= 0.0 && nms_iou < 1.0) || max_detections < 1) {
    throw std::invalid_argument("merge_detections: nms_iou must be in [0, 1) and max_detections >= 1");
  }
  std::vector<Box> boxes;
  std::vector<double> scores;
  for (const auto & d : detections) {
    boxes.push_back(d.box);
    scores.push_back(d.score);
  }
  std::vector<ClassDetection> out;
  for (const std::size_t i : non_maximum_suppression(boxes, scores, nms_iou, static_cast<std::size_t>(max_detections))) {
    out.push_back(detections[i]);
  }
  return out;
}

void ModelTrainingParams::validate() const
{
  auto fail = [](const std::string & what) {
    throw std::invalid_argument("ModelTrainingParams." + what);
  };
  if (classes.empty()) {
    fail("classes is empty");
  }
  if (window_area < 144) {
    fail("window_area must be >= 144");
  }
  if (num_patches < 1 || boost_rounds < 1 || jitter_copies < 0 || negatives_per_image < 1 ||
    hard_negative_rounds < 0 || hard_negatives_per_image < 0 || stride < 1 || candidates_per_image < 1 ||
    max_mining_scenes < 0 || max_calibration_scenes < 0 || cross_fit_folds < 0)
  {
    fail("counts: num_patches, boost_rounds, negatives_per_image, stride, candidates_per_image >= 1; others >= 0");
  }
  if (!(scale_step > 1.0)) {
    fail("scale_step must be > 1");
  }
  for (std::size_t k = 0; k < cascade_stumps.size(); ++k) {
    if (cascade_stumps[k] < 1 || (k > 0 && cascade_stumps[k] <= cascade_stumps[k - 1])) {
      fail("cascade_stumps must be >= 1 and strictly increasing");
    }
  }
  if (!(cascade_keep > 0.0 && cascade_keep <= 1.0)) {
    fail("cascade_keep must be in (0, 1]");
  }
  if (!(combined_candidate_nms >= 0.0 && combined_candidate_nms < 1.0) || combined_candidate_max < 1) {
    fail("combined candidates: need combined_candidate_nms in [0, 1) and combined_candidate_max >= 1");
  }
  if (!(box_vote_iou >= 0.0 && box_vote_iou < 1.0) || !(box_vote_scale > 0.0)) {
    fail("box voting: need box_vote_iou in [0, 1) and box_vote_scale > 0");
  }
  if (!(negative_max_iou >= 0.0 && negative_max_iou < 0.5)) {
    fail("negative_max_iou must be in [0, 0.5)");
  }
  if (!(border_overhang >= 0.0 && border_overhang <= 0.5) || truncation_copies < 0 ||
    (truncation_copies > 0 && !(border_overhang > 0.0)))
  {
    fail("border_overhang must be in [0, 0.5], truncation_copies >= 0 (and > 0 only with border_overhang > 0)");
  }
  if (combined_candidates != "patch_2d" && combined_candidates != "patch_3d") {
    fail("combined_candidates must be patch_2d or patch_3d, not '" + combined_candidates + "'");
  }
  try {
    aspect_clusters.validate();
  } catch (const std::invalid_argument & e) {
    fail(std::string("aspect_clusters: ") + e.what());
  }
}

struct ModelSet::Impl
{
  std::vector<ClassModel> classes;
  ModelManifest manifest;
};

ModelSet::ModelSet() : impl_(std::make_unique<Impl>()) {}
ModelSet::~ModelSet() = default;
ModelSet::ModelSet(ModelSet &&) noexcept = default;
ModelSet & ModelSet::operator=(ModelSet &&) noexcept = default;

const std::vector<std::string> & ModelSet::detector_names()
{
  static const std::vector<std::string> names{"patch_2d", "patch_3d", "features_3d", "combined"};
  return names;
}

std::vector<std::string> ModelSet::classes() const
{
  std::vector<std::string> out;
  for (const auto & c : impl_->classes) {
    out.push_back(c.name);
  }
  return out;
}

bool ModelSet::has(const std::string & detector) const
{
  if (impl_->classes.empty()) {
    return false;
  }
  for (const auto & c : impl_->classes) {
    const bool ok = detector == "patch_2d" ? c.has_2d : detector == "patch_3d" ? c.has_3d :
      detector == "features_3d" ? c.has_f3d : detector == "combined" ? c.has_comb : false;
    if (!ok) {
      return false;
    }
  }
  return true;
}

bool ModelSet::needs_scanner_depth(const std::string & detector) const
{
  return std::any_of(impl_->classes.begin(), impl_->classes.end(), [&](const ClassModel & c) {
      const bool p3 = c.has_3d && std::any_of(c.patch_3d.subs.begin(), c.patch_3d.subs.end(), [](const SubModel & s) {
          return s.detector.params().use_no_return;
        });
      return ((detector.empty() || detector == "patch_3d") && p3) ||
      ((detector.empty() || detector == "features_3d") && c.has_f3d && c.f3d_returns) ||
      ((detector.empty() || detector == "combined") && c.has_comb &&
      (c.comb_returns || (p3 && (c.combined_from_3d || c.combined_uses_3d))));
    });
}

const ModelManifest & ModelSet::manifest() const
{
  return impl_->manifest;
}

ModelManifest & ModelSet::manifest()
{
  return impl_->manifest;
}

std::vector<ClassDetection> suppress_across_classes(const std::vector<ClassDetection> & detections,
  double iou_threshold)
{
  std::vector<Box> boxes;
  std::vector<double> probabilities;
  std::vector<int> classes;
  std::vector<std::string> names;
  for (const auto & d : detections) {
    boxes.push_back(d.box);
    probabilities.push_back(d.probability);
    const auto it = std::find(names.begin(), names.end(), d.class_name);
    classes.push_back(static_cast<int>(it - names.begin()));
    if (it == names.end()) {
      names.push_back(d.class_name);
    }
  }
  auto kept = non_maximum_suppression(boxes, probabilities, iou_threshold,
    std::numeric_limits<std::size_t>::max(), classes);
  std::sort(kept.begin(), kept.end());  // back to the input order
  std::vector<ClassDetection> out;
  for (const std::size_t i : kept) {
    out.push_back(detections[i]);
  }
  return out;
}

std::vector<ClassDetection> ModelSet::detect(const SceneInput & scene, const std::string & detector,
  double cross_class_iou) const
{
  if (!(cross_class_iou >= 0.0 && cross_class_iou <= 1.0)) {
    throw std::invalid_argument("ModelSet::detect: cross_class_iou must be in [0, 1]");
  }
  const auto & names = detector_names();
  if (std::find(names.begin(), names.end(), detector) == names.end()) {
    throw std::invalid_argument("ModelSet::detect: unknown detector '" + detector +
      "' (expected patch_2d, patch_3d, features_3d or combined)");
  }
  check_scene(scene, detector != "patch_2d", needs_scanner_depth(detector));
  // The patch detectors read the grey image: converted once here, not in every detector call and
  // (combined) for every candidate window the patch_3d score is computed on.
  SceneInput grey = scene;
  if (scene.image.type() == CV_8UC3) {
    cv::cvtColor(scene.image, grey.image, cv::COLOR_BGR2GRAY);
  }
  std::vector<ClassDetection> out;
  PyramidCache pyramid;  // the levels every class's sub-models share
  for (const auto & m : impl_->classes) {
    std::vector<ClassDetection> d;
    if (detector == "patch_2d" || detector == "patch_3d") {
      const bool three = detector == "patch_3d";
      if (three ? !m.has_3d : !m.has_2d) {
        throw std::invalid_argument("ModelSet::detect: class '" + m.name + "' has no " + detector + " model");
      }
      d = run_patch_model(m.name, three ? m.patch_3d : m.patch_2d, three ? m.det_3d : m.det_2d, grey, three,
        (three ? m.patch_3d : m.patch_2d).max_detections, pyramid);
    } else {
      const bool comb = detector == "combined";
      if (comb ? !m.has_comb : !m.has_f3d) {
        throw std::invalid_argument("ModelSet::detect: class '" + m.name + "' has no " + detector + " model");
      }
      d = rescore(m, grey, comb, pyramid);
    }
    out.insert(out.end(), d.begin(), d.end());
  }
  return cross_class_iou < 1.0 ? suppress_across_classes(out, cross_class_iou) : out;
}

namespace
{

/// A class's training labels, grouped by aspect.
struct ClassLabels
{
  std::vector<std::vector<Box>> all;                 ///< per scene: every label of the class
  std::vector<std::vector<std::vector<Box>>> pos;    ///< [group][scene]: the group's positives
  std::vector<double> aspects;                       ///< per group: window aspect (median h / w)
  std::vector<std::vector<double>> widths, metric_w, metric_h;  ///< per group
};

/// Median over the class's positives (every aspect group) of the fraction of their central half
/// without a laser return (compute_return_features' second value); NaN without positives.
double median_central_no_return(const std::vector<SceneRecord> & scenes, const ClassLabels & lab)
{
  std::vector<double> v;
  for (const auto & group : lab.pos) {
    for (std::size_t i = 0; i < group.size(); ++i) {
      for (const Box & b : group[i]) {
        v.push_back(compute_return_features(scenes[i].scanner_depth, b)(1));
      }
    }
  }
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : percentile(v, 0.5);
}

ClassLabels class_labels(const std::vector<SceneRecord> & scenes, const std::string & cls,
  const ModelTrainingParams & params)
{
  struct Pos
  {
    std::size_t scene;
    Box box;
    double mw, mh;
  };
  std::vector<Pos> pos;
  std::vector<double> aspects;
  ClassLabels out;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto & s = scenes[i];
    std::vector<Box> all;
    for (const auto & l : s.labels) {
      if (l.class_name != cls) {
        continue;
      }
      all.push_back(l.box);
      if (l.difficult || (params.skip_truncated && l.truncated) || !(l.box.w >= 4.0) || !(l.box.h >= 4.0)) {
        continue;
      }
      const double z = median_depth(s.depth, l.box);
      pos.push_back(Pos{i, l.box, std::isfinite(z) ? l.box.w * z / s.intrinsics.fx : std::nan(""),
          std::isfinite(z) ? l.box.h * z / s.intrinsics.fy : std::nan("")});
      aspects.push_back(l.box.h / l.box.w);
    }
    out.all.push_back(std::move(all));
  }
  if (pos.size() < 3) {
    throw std::invalid_argument("ModelSet::train: class '" + cls + "' has " + std::to_string(pos.size()) +
      " usable labels (need at least 3)");
  }
  const AspectClusters groups = cluster_aspects(aspects, params.aspect_clusters);
  const std::size_t k = groups.centres.size();
  out.pos.assign(k, std::vector<std::vector<Box>>(scenes.size()));
  out.widths.assign(k, {});
  out.metric_w.assign(k, {});
  out.metric_h.assign(k, {});
  std::vector<std::vector<double>> group_aspects(k);
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const auto g = static_cast<std::size_t>(groups.assignment[i]);
    out.pos[g][pos[i].scene].push_back(pos[i].box);
    out.widths[g].push_back(pos[i].box.w);
    group_aspects[g].push_back(aspects[i]);
    if (std::isfinite(pos[i].mw)) {
      out.metric_w[g].push_back(pos[i].mw);
      out.metric_h[g].push_back(pos[i].mh);
    }
  }
  for (std::size_t g = 0; g < k; ++g) {
    out.aspects.push_back(percentile(group_aspects[g], 0.5));
  }
  // Boxes near another group's window aspect train that group too (the scale and pruning ranges
  // stay those of the group's own boxes).
  const double share = std::log(params.aspect_clusters.share_factor);
  if (share > 0.0 && k > 1) {
    for (std::size_t i = 0; i < pos.size(); ++i) {
      for (std::size_t g = 0; g < k; ++g) {
        if (static_cast<int>(g) != groups.assignment[i] && std::abs(std::log(aspects[i] / out.aspects[g])) < share) {
          out.pos[g][pos[i].scene].push_back(pos[i].box);
        }
      }
    }
  }
  return out;
}

/// Patch detector parameters of aspect group g (window, pyramid, pruning, seeds).
PatchDetectorParams group_params(const ClassLabels & lab, std::size_t g, const std::string & cls,
  const ModelTrainingParams & params, std::uint64_t seed, bool depth)
{
  PatchDetectorParams p;
  p.class_name = cls;
  const double aspect = std::clamp(lab.aspects[g], 0.4, 2.5);
  const int ww = std::clamp(static_cast<int>(std::lround(std::sqrt(params.window_area / aspect))), 12, 48);
  const int wh = std::clamp(static_cast<int>(std::lround(ww * aspect)), 12, 48);
  p.window = cv::Size(ww, wh);
  p.dictionary.num_patches = params.num_patches;
  p.boost.rounds = params.boost_rounds;
  p.jitter_copies = params.jitter_copies;
  p.border_overhang = params.border_overhang;
  p.negative_max_iou = params.negative_max_iou;
  p.truncation_copies = params.truncation_copies;
  p.negatives_per_image = params.negatives_per_image;
  p.hard_negative_rounds = params.hard_negative_rounds;
  p.hard_negatives_per_image = params.hard_negatives_per_image;
  p.max_mining_images = params.max_mining_scenes;
  p.stride = params.stride;
  p.cascade_stumps = params.cascade_stumps;
  p.cascade_keep = params.cascade_keep;
  p.box_vote_iou = params.box_vote_iou;
  p.box_vote_scale = params.box_vote_scale;
  p.scale_step = params.scale_step;
  const auto & widths = lab.widths[g];
  p.max_scale = std::min(1.5, ww / std::max(4.0, percentile(widths, 0.03)));
  p.min_scale = std::min(p.max_scale, ww / percentile(widths, 0.97));
  p.score_threshold = -1.5;
  p.max_detections = 50;
  // Group 0 keeps the seeds a single-model class always had.
  const std::uint64_t sd = seed + 10 * static_cast<std::uint64_t>(g) + (depth ? 1 : 0);
  p.seed = sd;
  p.dictionary.seed = sd;
  p.use_depth = depth;
  p.use_no_return = depth && params.no_return_channel;
  if (p.use_no_return) {  // the fourth channel adds its share of patches instead of taking it from the others
    p.dictionary.num_patches += params.num_patches / 3;
  }
  if (!lab.metric_w[g].empty()) {
    p.pruning.min_width = 0.8 * percentile(lab.metric_w[g], 0.02);
    p.pruning.max_width = 1.25 * percentile(lab.metric_w[g], 0.98);
    p.pruning.min_height = 0.8 * percentile(lab.metric_h[g], 0.02);
    p.pruning.max_height = 1.25 * percentile(lab.metric_h[g], 0.98);
  }
  return p;
}

/// Trains one sub-model per aspect group on the scenes `idx` (positives: the group's boxes;
/// every other label of the class is neither positive nor negative).
std::vector<PatchDetector> train_groups(const std::vector<SceneRecord> & scenes, const std::vector<std::size_t> & idx,
  const ClassLabels & lab, const std::string & cls, const ModelTrainingParams & params, std::uint64_t seed,
  bool depth, int max_mining, int * positives, int * patches)
{
  std::vector<PatchDetector> out;
  for (std::size_t g = 0; g < lab.pos.size(); ++g) {
    std::vector<TrainingImage> images;
    for (const std::size_t i : idx) {
      TrainingImage ti;
      ti.image = scenes[i].image;
      ti.depth = scenes[i].depth;
      ti.scanner_depth = scenes[i].scanner_depth;
      ti.fx = scenes[i].intrinsics.fx;
      ti.fy = scenes[i].intrinsics.fy;
      ti.objects = lab.pos[g][i];
      // The class's other labels (another group's, truncated, difficult): no negative overlaps them.
      for (const Box & b : lab.all[i]) {
        const auto same = [&b](const Box & o) {return o.x == b.x && o.y == b.y && o.w == b.w && o.h == b.h;};
        if (std::none_of(ti.objects.begin(), ti.objects.end(), same)) {
          ti.ignore.push_back(b);
        }
      }
      images.push_back(std::move(ti));
    }
    PatchDetectorParams p = group_params(lab, g, cls, params, seed, depth);
    p.max_mining_images = max_mining;
    TrainingReport r;
    out.push_back(PatchDetector::train(images, p, &r));
    if (positives != nullptr) {
      *positives += r.positives;
    }
    if (patches != nullptr) {
      *patches += r.final_patches;
    }
  }
  return out;
}

void fit_logistic(LogisticRegression & lr, const std::vector<Eigen::VectorXd> & rows, const std::vector<int> & y,
  const std::string & cls, const std::string & what, int squared_from = -1)
{
  if (rows.empty() || std::count(y.begin(), y.end(), 1) == 0 || std::count(y.begin(), y.end(), 0) == 0) {
    throw std::invalid_argument("ModelSet::train: class '" + cls + "': " + what +
      " calibration needs positive and negative training detections (none of one kind on the calibration "
      "scenes; with no false one, the detector or its soft cascade separates them: train on harder or more "
      "scenes, or without the cascade)");
  }
  Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), rows.front().size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    x.row(static_cast<Eigen::Index>(k)) = rows[k].transpose();
  }
  LogisticParams lp;
  lp.squared_from = squared_from;
  lr.fit(x, y, lp);
}

/// Per sub-model calibration from its detections above its threshold (positive: IoU > 0.5 with a
/// label of the class).
std::vector<LogisticRegression> calibrate_groups(const std::vector<PatchDetector> & dets,
  const std::vector<SceneDetections> & found, const std::vector<std::size_t> & scene_of,
  const ClassLabels & lab, const std::string & cls, const std::string & what)
{
  std::vector<LogisticRegression> out;
  for (std::size_t g = 0; g < dets.size(); ++g) {
    std::vector<Eigen::VectorXd> rows;
    std::vector<int> y;
    for (std::size_t j = 0; j < found.size(); ++j) {
      for (const auto & d : found[j][g]) {
        if (d.score > dets[g].params().score_threshold) {
          rows.push_back(one(d.score));
          y.push_back(matches_any(d.box, lab.all[scene_of[j]]) ? 1 : 0);
        }
      }
    }
    LogisticRegression lr;
    fit_logistic(lr, rows, y, cls, what + (dets.size() > 1 ? " sub-model " + std::to_string(g) : ""));
    out.push_back(std::move(lr));
  }
  return out;
}

std::vector<std::size_t> evenly_spaced(std::size_t n, int max_count)
{
  const std::size_t m = max_count > 0 ? std::min(n, static_cast<std::size_t>(max_count)) : n;
  std::vector<std::size_t> out;
  for (std::size_t j = 0; j < m; ++j) {
    out.push_back(j * n / m);
  }
  return out;
}

/// Whether the no-return regions localise class `cls` better: AP of the merged patch_3d detections
/// of the calibration scenes (`merged`, parallel to `cal`; out of fold with cross-fitting), with
/// the boxes as detected and moved by refined_boxes.
std::pair<double, double> refinement_aps(const std::string & cls,
  const std::vector<std::vector<ClassDetection>> & merged, double nms_iou, const std::vector<std::size_t> & cal,
  const std::vector<SceneRecord> & scenes)
{
  std::vector<Detection> as_found, refined;
  std::vector<GroundTruth> gt;
  for (std::size_t j = 0; j < cal.size(); ++j) {
    const SceneRecord & sc = scenes[cal[j]];
    const int id = static_cast<int>(j);
    for (const auto & l : sc.labels) {
      if (l.class_name == cls) {
        gt.push_back(GroundTruth{id, cls, l.box, l.difficult});
      }
    }
    for (const auto & d : merged[j]) {
      as_found.push_back(Detection{id, cls, d.box, d.score});
    }
    for (const auto & d : refined_boxes(merged[j], sc.scanner_depth, nms_iou)) {
      refined.push_back(Detection{id, cls, d.box, d.score});
    }
  }
  return {evaluate_class(as_found, gt, cls).average_precision, evaluate_class(refined, gt, cls).average_precision};
}

}  // namespace

ModelSet ModelSet::train(const std::vector<SceneRecord> & scenes, const ModelTrainingParams & params_in,
  std::vector<ClassTrainingLog> * log, const TrainingProgress & progress)
{
  auto stage = [&](const std::string & cls, const std::string & what) {
      if (progress) {
        progress(cls + ": " + what);
      }
    };
  params_in.validate();
  if (scenes.empty()) {
    throw std::invalid_argument("ModelSet::train: no training scenes");
  }
  for (const auto & s : scenes) {
    if (s.image.empty() || s.depth.type() != CV_32FC1 || s.depth.size() != s.image.size()) {
      throw std::invalid_argument("ModelSet::train: scene " + std::to_string(s.id) +
        " lacks a colour image or a CV_32FC1 depth image of its size");
    }
  }
  // The return features and the no-return channel need the scanner's depth of every scene (an
  // imported dataset may have none).
  const bool scanner = std::all_of(scenes.begin(), scenes.end(), [](const SceneRecord & s) {
      return s.scanner_depth.type() == CV_32FC1 && s.scanner_depth.size() == s.image.size();
    });
  ModelTrainingParams params = params_in;
  if (!scanner && (params.return_features || params.no_return_channel)) {
    const std::string off = params.return_features && params.no_return_channel ?
      "return features off, no-return channel off" :
      params.return_features ? "return features off" : "no-return channel off";
    stage("every class", off + " (a scene has no scanner depth of the image's size)");
    params.return_features = false;
    params.no_return_channel = false;
  }
  const bool returns = params.return_features;
  ModelSet set;
  std::uint64_t class_seed = params.seed;
  std::vector<std::size_t> every(scenes.size());
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    every[i] = i;
  }
  const std::vector<std::size_t> cal = evenly_spaced(scenes.size(), params.max_calibration_scenes);
  const int folds = params.cross_fit_folds >= 2 && static_cast<int>(scenes.size()) >= 2 * params.cross_fit_folds ?
    params.cross_fit_folds : 1;
  for (const auto & cls : params.classes) {
    const auto t0 = std::chrono::steady_clock::now();
    ClassModel m;
    m.name = cls;
    m.candidates_per_image = params.candidates_per_image;
    const ClassLabels lab = class_labels(scenes, cls, params);
    ClassTrainingLog lg;
    lg.class_name = cls;
    lg.sub_model_aspects = lab.aspects;
    const std::string groups = std::to_string(lab.aspects.size()) + " aspect sub-model(s) on " +
      std::to_string(scenes.size()) + " scenes";
    // The no-return channel for a laser-dark class only: for the others the mask is mostly the
    // laser's shadows, and its patches take the place of better ones.
    ModelTrainingParams cp = params;
    if (params.no_return_channel) {
      const double dark = median_central_no_return(scenes, lab);
      cp.no_return_channel = dark > kDarkClassMedian;
      char line[160];
      std::snprintf(line, sizeof(line), "patch_3d no-return channel %s (median %.2f of its boxes' central half "
        "without laser return; on above %.2f)", cp.no_return_channel ? "on" : "off", dark, kDarkClassMedian);
      stage(cls, line);
    }
    stage(cls, "patch_2d, " + groups);
    const auto d2 = train_groups(scenes, every, lab, cls, cp, class_seed, false, params.max_mining_scenes,
      &lg.positives, &lg.patches_2d);
    stage(cls, "patch_3d, " + groups);
    const auto d3 = train_groups(scenes, every, lab, cls, cp, class_seed, true, params.max_mining_scenes,
      nullptr, &lg.patches_3d);

    // Detections on the calibration scenes for the calibrations and the logistic models: from
    // sub-models trained on the other folds (cross-fitting), or from the final sub-models.
    std::vector<SceneDetections> found2(cal.size());
    std::vector<SceneDetections> found3(cal.size());
    std::vector<SceneDetections> found3c;  // with combined_candidate_nms: combined's candidates
    const bool loose = params.combined_candidates == "patch_3d" && params.combined_candidate_nms > 0.0;
    if (loose) {
      found3c.resize(cal.size());
    }
    std::vector<std::vector<PatchDetector>> scorer3;  // per fold: patch_3d sub-models for window scores
    std::vector<std::size_t> fold_of(cal.size(), 0);
    auto collect = [&](const std::vector<PatchDetector> & dd2, const std::vector<PatchDetector> & dd3, int f) {
        std::vector<PatchDetector> fc;
        for (const auto & d : dd2) {
          fc.push_back(candidate_detector(d, params.candidates_per_image));
        }
        const auto dd3c = loose ?
          loose_detectors(dd3, params.combined_candidate_nms, params.combined_candidate_max) :
          std::vector<PatchDetector>{};
        for (std::size_t j = 0; j < cal.size(); ++j) {
          if (folds < 2 || static_cast<int>(cal[j] % static_cast<std::size_t>(folds)) == f) {
            const SceneInput in = scenes[cal[j]].input();
            PyramidCache pyramid;
            found2[j] = detect_groups(fc, in, false, pyramid);
            found3[j] = detect_groups(dd3, in, true, pyramid);
            if (loose) {
              found3c[j] = detect_groups(dd3c, in, true, pyramid);
            }
            fold_of[j] = scorer3.size();
          }
        }
        scorer3.push_back(dd3);
      };
    if (folds >= 2) {
      for (int f = 0; f < folds; ++f) {
        std::vector<std::size_t> train_idx;
        for (std::size_t i = 0; i < scenes.size(); ++i) {
          if (static_cast<int>(i % static_cast<std::size_t>(folds)) != f) {
            train_idx.push_back(i);
          }
        }
        const int mining = params.max_mining_scenes > 0 ?
          std::max(1, params.max_mining_scenes * (folds - 1) / folds) : 0;
        const std::uint64_t fs = class_seed + 100 * static_cast<std::uint64_t>(f + 1);
        stage(cls, "cross-fitting fold " + std::to_string(f + 1) + "/" + std::to_string(folds) + " (patch_2d and " +
          "patch_3d on " + std::to_string(train_idx.size()) + " scenes, detection on the rest)");
        collect(train_groups(scenes, train_idx, lab, cls, cp, fs, false, mining, nullptr, nullptr),
          train_groups(scenes, train_idx, lab, cls, cp, fs, true, mining, nullptr, nullptr), f);
      }
    } else {
      collect(d2, d3, 0);
    }
    stage(cls, "calibration, features_3d and combined on " + std::to_string(cal.size()) + " scenes");
    const auto cal2 = calibrate_groups(d2, found2, cal, lab, cls, "patch_2d");
    const auto cal3 = calibrate_groups(d3, found3, cal, lab, cls, "patch_3d");
    for (std::size_t g = 0; g < d2.size(); ++g) {
      m.patch_2d.subs.push_back(SubModel{d2[g], cal2[g]});
      m.patch_3d.subs.push_back(SubModel{d3[g], cal3[g]});
    }
    m.patch_2d.max_detections = d2.front().params().max_detections;
    m.patch_3d.max_detections = d3.front().params().max_detections;
    m.patch_2d.nms_iou = d2.front().params().nms_iou;
    m.patch_3d.nms_iou = d3.front().params().nms_iou;
    m.has_2d = m.has_3d = true;
    m.combined_from_3d = params.combined_candidates == "patch_3d";
    if (loose) {
      m.comb_candidate_nms = params.combined_candidate_nms;
      m.comb_candidate_max = params.combined_candidate_max;
    }
    m.combined_uses_3d = params.combined_uses_patch_3d && !m.combined_from_3d;
    m.f3d_returns = m.comb_returns = returns;
    m.prepare();
    // patch_3d's detections on each calibration scene, merged as at detection time.
    std::vector<std::vector<ClassDetection>> merged3;
    for (const auto & f : found3) {
      merged3.push_back(merge_sub_models(cls, m.patch_3d, f, m.patch_3d.max_detections));
    }
    if (returns && params.refine_boxes_from_returns) {
      const auto [before, after] = refinement_aps(cls, merged3, m.patch_3d.nms_iou, cal, scenes);
      m.refine_boxes = after > before;
      char line[160];
      std::snprintf(line, sizeof line, "combined's boxes from the no-return regions %s (calibration patch_3d AP "
        "%.3f as detected, %.3f refined)", m.refine_boxes ? "on" : "off", before, after);
      stage(cls, line);
    }

    // features_3d / combined: the merged candidates of the calibration scenes (merged as at
    // detection time), rescored.
    std::vector<int> y2, y3;  // labels of the patch_2d / patch_3d candidates
    std::vector<Eigen::VectorXd> f3, fc;
    for (std::size_t j = 0; j < cal.size(); ++j) {
      const SceneInput in = scenes[cal[j]].input();
      for (const auto & c : merge_sub_models(cls, m.patch_2d, found2[j], params.candidates_per_image)) {
        const auto f = window_features(in, c.box, returns);
        f3.push_back(f);
        y2.push_back(matches_any(c.box, lab.all[cal[j]]) ? 1 : 0);
        if (!m.combined_from_3d) {
          fc.push_back(m.combined_uses_3d ?
            combined_row(c.score, window_score_3d(m.patch_3d, scorer3[fold_of[j]], in, c.box), f) :
            combine_features(c.score, f));
        }
      }
      if (m.combined_from_3d) {
        const auto loose3 = loose ?
          merge_sub_models(cls, m.patch_3d, found3c[j], m.comb_candidate_max, m.comb_candidate_nms) :
          std::vector<ClassDetection>{};
        for (const auto & c : loose ? loose3 : merged3[j]) {
          fc.push_back(combine_features(c.score, window_features(in, c.box, returns)));
          y3.push_back(matches_any(c.box, lab.all[cal[j]]) ? 1 : 0);
        }
      }
    }
    // The 3-D features (not the detector scores) also enter squared: most of them tell an object
    // by a band (metric size, height above the support), which a linear term cannot express.
    const int scores = m.combined_uses_3d ? 2 : 1;
    fit_logistic(m.features_3d, f3, y2, cls, "features_3d", params.squared_3d_features ? 0 : -1);
    fit_logistic(m.combined, fc, m.combined_from_3d ? y3 : y2, cls, "combined",
      params.squared_3d_features ? scores : -1);
    m.has_f3d = m.has_comb = true;
    lg.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    set.impl_->manifest.training_seconds[cls] = lg.seconds;
    if (log != nullptr) {
      log->push_back(lg);
    }
    set.impl_->classes.push_back(std::move(m));
    class_seed += 1000;
  }
  set.impl_->manifest.seed = params.seed;
  set.impl_->manifest.training_scenes = static_cast<int>(scenes.size());
  return set;
}

void ModelSet::save(const std::string & dir) const
{
  fs::create_directories(dir);
  const auto & man = impl_->manifest;
  YAML::Emitter o;
  o.SetDoublePrecision(10);
  o << YAML::BeginMap;
  o << YAML::Key << "format" << YAML::Value << kManifestFormat;
  o << YAML::Key << "classes" << YAML::Value << YAML::Flow << classes();
  o << YAML::Key << "models" << YAML::Value << YAML::BeginMap;
  for (const auto & m : impl_->classes) {
    o << YAML::Key << m.name << YAML::Value << YAML::BeginMap;
    for (const auto & d : detector_names()) {
      o << YAML::Key << d << YAML::Value << (m.name + "_" + d + ".yaml");
    }
    o << YAML::EndMap;
  }
  o << YAML::EndMap;
  o << YAML::Key << "provenance" << YAML::Value << YAML::BeginMap;
  o << YAML::Key << "command" << YAML::Value << man.command;
  o << YAML::Key << "seed" << YAML::Value << man.seed;
  o << YAML::Key << "dataset" << YAML::Value << man.dataset;
  o << YAML::Key << "dataset_definition" << YAML::Value << man.dataset_definition;
  o << YAML::Key << "training_scenes" << YAML::Value << man.training_scenes;
  o << YAML::Key << "training_seconds" << YAML::Value << YAML::BeginMap;
  for (const auto & [k, v] : man.training_seconds) {
    o << YAML::Key << k << YAML::Value << v;
  }
  o << YAML::EndMap << YAML::EndMap;
  o << YAML::Key << "evaluation" << YAML::Value << YAML::BeginMap;
  o << YAML::Key << "scene_set" << YAML::Value << man.figures_scene_set;
  o << YAML::Key << "definition_file" << YAML::Value << man.figures_definition_file;
  o << YAML::Key << "seed" << YAML::Value << man.figures_seed;
  o << YAML::Key << "scenes" << YAML::Value << man.figures_scenes;
  o << YAML::Key << "frames" << YAML::Value << man.figures_frames;
  o << YAML::Key << "world_offices" << YAML::Value << man.figures_world_offices;
  o << YAML::Key << "figures" << YAML::Value << YAML::BeginSeq;
  for (const auto & f : man.figures) {
    o << YAML::Flow << YAML::BeginMap << YAML::Key << "class" << YAML::Value << f.class_name << YAML::Key <<
      "detector" << YAML::Value << f.detector << YAML::Key << "ap" << YAML::Value << f.ap << YAML::Key <<
      "max_f1" << YAML::Value << f.max_f1 << YAML::EndMap;
  }
  o << YAML::EndSeq << YAML::EndMap;
  o << YAML::EndMap;
  write_text((fs::path(dir) / "manifest.yaml").string(), std::string(o.c_str()) + "\n");

  for (const auto & m : impl_->classes) {
    for (const auto & d : detector_names()) {
      YAML::Emitter e;
      e << YAML::BeginMap;
      e << YAML::Key << "format" << YAML::Value << kClassModelFormat;
      e << YAML::Key << "class" << YAML::Value << m.name;
      e << YAML::Key << "detector" << YAML::Value << d;
      if (d == "patch_2d" || d == "patch_3d") {
        const PatchModel & pm = d == "patch_3d" ? m.patch_3d : m.patch_2d;
        e << YAML::Key << "score" << YAML::Value << (pm.raw_scores ? kRawScore : kCalibratedScore);
        e << YAML::Key << "merge" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "nms_iou" <<
          YAML::Value << pm.nms_iou << YAML::Key << "max_detections" << YAML::Value << pm.max_detections <<
          YAML::EndMap;
        e << YAML::Key << "sub_models" << YAML::Value << YAML::BeginSeq;
        for (const auto & sub : pm.subs) {
          const cv::Size w = sub.detector.params().window;
          e << YAML::BeginMap;
          e << YAML::Key << "aspect" << YAML::Value << static_cast<double>(w.height) / w.width;
          e << YAML::Key << "calibration" << YAML::Value << YAML::Load(sub.calibration.to_yaml());
          e << YAML::Key << "patch_detector" << YAML::Value << YAML::Load(sub.detector.to_yaml());
          e << YAML::EndMap;
        }
        e << YAML::EndSeq;
      } else {
        const bool from_3d = d == "combined" && m.combined_from_3d;
        e << YAML::Key << "candidates" << YAML::Value << YAML::BeginMap;
        e << YAML::Key << "detector" << YAML::Value << (from_3d ? "patch_3d" : "patch_2d");
        e << YAML::Key << "per_image" << YAML::Value << m.candidates_per_image;
        if (from_3d && m.comb_candidate_nms > 0.0) {  // absent = patch_3d's own detections
          e << YAML::Key << "nms_iou" << YAML::Value << m.comb_candidate_nms;
          e << YAML::Key << "max_candidates" << YAML::Value << m.comb_candidate_max;
        }
        e << YAML::Key << "score" << YAML::Value <<
          ((from_3d ? m.patch_3d : m.patch_2d).raw_scores ? kRawScore : kCalibratedScore);
        e << YAML::EndMap;
        const bool with_returns = d == "combined" ? m.comb_returns : m.f3d_returns;
        const std::string scores = d != "combined" ? "" : from_3d ? "patch_3d score, " :
          m.combined_uses_3d ? "patch_2d score, patch_3d score, " : "patch_2d score, ";
        e << YAML::Key << "features" << YAML::Value <<
          "[" + scores + "3-D features" + (with_returns ? ", return features]" : "]");
        if (d == "combined") {
          e << YAML::Key << "uses_patch_3d" << YAML::Value << m.combined_uses_3d;
        }
        e << YAML::Key << "return_features" << YAML::Value << with_returns;
        if (d == "combined") {
          e << YAML::Key << "boxes_from_returns" << YAML::Value << m.refine_boxes;
        }
        e << YAML::Key << "logistic" << YAML::Value <<
          YAML::Load((d == "combined" ? m.combined : m.features_3d).to_yaml());
      }
      e << YAML::EndMap;
      write_text((fs::path(dir) / (m.name + "_" + d + ".yaml")).string(), std::string(e.c_str()) + "\n");
    }
  }
}

ModelSet ModelSet::load(const std::string & dir)
{
  const std::string mpath = (fs::path(dir) / "manifest.yaml").string();
  YAML::Node root;
  try {
    root = YAML::Load(read_text(mpath));
  } catch (const YAML::Exception & e) {
    throw ModelFileError("'" + mpath + "': not valid YAML: " + e.what());
  }
  auto need = [](const YAML::Node & n, const char * key, const std::string & file, const std::string & where) {
      if (!n[key]) {
        throw ModelFileError("'" + file + "' " + where + ": missing field '" + key + "'");
      }
      return n[key];
    };
  try {
    const std::string fmt = need(root, "format", mpath, "top level").as<std::string>();
    if (fmt != kManifestFormat && fmt != kManifestFormatV1) {
      throw ModelFileError("'" + mpath + "': field 'format' must be " + std::string(kManifestFormat) + " or " +
        kManifestFormatV1);
    }
  } catch (const YAML::Exception &) {
    throw ModelFileError("'" + mpath + "': field 'format' must be a string");
  }
  ModelSet set;
  auto & man = set.impl_->manifest;
  std::vector<std::string> classes;
  try {
    classes = need(root, "classes", mpath, "top level").as<std::vector<std::string>>();
  } catch (const YAML::Exception &) {
    throw ModelFileError("'" + mpath + "': field 'classes' must be a list of class names");
  }
  if (classes.empty()) {
    throw ModelFileError("'" + mpath + "': field 'classes' is empty");
  }
  const YAML::Node models = need(root, "models", mpath, "top level");
  try {
    if (root["provenance"]) {
      const YAML::Node p = root["provenance"];
      man.command = p["command"] ? p["command"].as<std::string>() : "";
      man.seed = p["seed"] ? p["seed"].as<std::uint64_t>() : 0;
      man.dataset = p["dataset"] ? p["dataset"].as<std::string>() : "";
      man.dataset_definition = p["dataset_definition"] ? p["dataset_definition"].as<std::string>() : "";
      man.training_scenes = p["training_scenes"] ? p["training_scenes"].as<int>() : 0;
      if (p["training_seconds"]) {
        for (const auto & kv : p["training_seconds"]) {
          man.training_seconds[kv.first.as<std::string>()] = kv.second.as<double>();
        }
      }
    }
    if (root["evaluation"]) {
      const YAML::Node e = root["evaluation"];
      man.figures_scene_set = e["scene_set"] ? e["scene_set"].as<std::string>() : "";
      man.figures_definition_file = e["definition_file"] ? e["definition_file"].as<std::string>() : "";
      man.figures_seed = e["seed"] ? e["seed"].as<std::uint64_t>() : 0;
      man.figures_scenes = e["scenes"] ? e["scenes"].as<int>() : 0;
      man.figures_frames = e["frames"] ? e["frames"].as<int>() : 0;
      man.figures_world_offices = e["world_offices"] ? e["world_offices"].as<int>() : 0;
      if (e["figures"]) {
        std::size_t i = 0;
        for (const auto & f : e["figures"]) {
          const std::string where = "evaluation.figures[" + std::to_string(i++) + "]";
          man.figures.push_back(ManifestFigure{need(f, "class", mpath, where).as<std::string>(),
            need(f, "detector", mpath, where).as<std::string>(), need(f, "ap", mpath, where).as<double>(),
            need(f, "max_f1", mpath, where).as<double>()});
        }
      }
    }
  } catch (const YAML::Exception & e) {
    throw ModelFileError("'" + mpath + "': bad provenance / evaluation value: " + e.what());
  }
  for (const auto & cls : classes) {
    const YAML::Node entry = models[cls];
    if (!entry || !entry.IsMap()) {
      throw ModelFileError("'" + mpath + "': field 'models." + cls + "' is missing (one file per detector)");
    }
    ClassModel m;
    m.name = cls;
    std::vector<std::pair<bool, bool>> candidate_raw;  // per features_3d / combined file: (from patch_3d, raw)
    for (const auto & det : detector_names()) {
      if (!entry[det]) {
        continue;  // a detector without a file is simply not available (has() says so)
      }
      std::string fname;
      try {
        fname = entry[det].as<std::string>();
      } catch (const YAML::Exception &) {
        throw ModelFileError("'" + mpath + "': field 'models." + cls + "." + det + "' must be a file name");
      }
      const std::string path = (fs::path(dir) / fname).string();
      YAML::Node n;
      try {
        n = YAML::Load(read_text(path));
      } catch (const YAML::Exception & e) {
        throw ModelFileError("'" + path + "': not valid YAML: " + e.what());
      }
      try {
        const std::string fmt = need(n, "format", path, "top level").as<std::string>();
        const bool v1 = fmt == kClassModelFormatV1;
        if ((fmt != kClassModelFormat && !v1) || need(n, "class", path, "top level").as<std::string>() != cls ||
          need(n, "detector", path, "top level").as<std::string>() != det)
        {
          throw ModelFileError("'" + path + "': fields 'format', 'class', 'detector' must be " +
            std::string(kClassModelFormat) + " (or " + kClassModelFormatV1 + "), " + cls + ", " + det);
        }
        // Score convention: format 1 files hold raw boosted scores; format 2 says which.
        auto raw_score = [&](const YAML::Node & holder, const std::string & where) {
            if (v1) {
              return true;
            }
            const std::string sc = need(holder, "score", path, where).as<std::string>();
            if (sc != kRawScore && sc != kCalibratedScore) {
              throw ModelFileError("'" + path + "': field '" + (where == "top level" ? "" : where + ".") +
                "score' must be " + kCalibratedScore + " or " + kRawScore);
            }
            return sc == kRawScore;
          };
        if (det == "patch_2d" || det == "patch_3d") {
          const bool three = det == "patch_3d";
          PatchModel pm;
          pm.raw_scores = raw_score(n, "top level");
          auto read_sub = [&](const YAML::Node & node, const std::string & where) {
              PatchDetector pd = PatchDetector::from_yaml(YAML::Dump(need(node, "patch_detector", path, where)));
              if (pd.params().use_depth != three || pd.params().class_name != cls) {
                throw ModelFileError("'" + path + "': field '" + where + "patch_detector.params': use_depth must be " +
                  std::string(three ? "true" : "false") + " and class_name " + cls);
              }
              LogisticRegression cal = LogisticRegression::from_yaml(YAML::Dump(need(node, "calibration", path, where)));
              if (cal.weights().size() != 1) {
                throw ModelFileError("'" + path + "': field '" + where + "calibration' must have one weight");
              }
              pm.subs.push_back(SubModel{std::move(pd), std::move(cal)});
            };
          if (v1) {
            read_sub(n, "");
            pm.nms_iou = pm.subs.front().detector.params().nms_iou;
            pm.max_detections = pm.subs.front().detector.params().max_detections;
          } else {
            const YAML::Node mg = need(n, "merge", path, "top level");
            pm.nms_iou = need(mg, "nms_iou", path, "merge").as<double>();
            pm.max_detections = need(mg, "max_detections", path, "merge").as<int>();
            if (!(pm.nms_iou >= 0.0 && pm.nms_iou < 1.0) || pm.max_detections < 1) {
              throw ModelFileError("'" + path + "': field 'merge': nms_iou must be in [0, 1), max_detections >= 1");
            }
            const YAML::Node subs = need(n, "sub_models", path, "top level");
            if (!subs.IsSequence() || subs.size() == 0) {
              throw ModelFileError("'" + path + "': field 'sub_models' must be a non-empty list");
            }
            for (std::size_t k = 0; k < subs.size(); ++k) {
              read_sub(subs[k], "sub_models[" + std::to_string(k) + "].");
            }
          }
          if (pm.raw_scores && pm.subs.size() != 1) {
            throw ModelFileError("'" + path + "': field 'score': " + std::string(kRawScore) +
              " needs exactly one sub-model (raw scores of several are not comparable)");
          }
          (three ? m.patch_3d : m.patch_2d) = std::move(pm);
          (three ? m.has_3d : m.has_2d) = true;
        } else {
          const YAML::Node c = need(n, "candidates", path, "top level");
          m.candidates_per_image = need(c, "per_image", path, "candidates").as<int>();
          if (m.candidates_per_image < 1) {
            throw ModelFileError("'" + path + "': field 'candidates.per_image' must be >= 1");
          }
          const bool comb = det == "combined";
          const std::string source = c["detector"] ? c["detector"].as<std::string>() : "patch_2d";
          if (source != "patch_2d" && !(comb && source == "patch_3d")) {
            throw ModelFileError("'" + path + "': field 'candidates.detector' must be patch_2d" +
              std::string(comb ? " or patch_3d" : ""));
          }
          candidate_raw.emplace_back(source == "patch_3d", raw_score(c, "candidates"));
          LogisticRegression lr = LogisticRegression::from_yaml(YAML::Dump(need(n, "logistic", path, "top level")));
          if (comb) {
            m.combined_from_3d = source == "patch_3d";
            m.combined_uses_3d = !v1 && need(n, "uses_patch_3d", path, "top level").as<bool>();
            if (m.combined_from_3d && m.combined_uses_3d) {
              throw ModelFileError("'" + path + "': uses_patch_3d must be false with patch_3d candidates (their "
                "patch_3d score is the first input)");
            }
            if (c["nms_iou"] || c["max_candidates"]) {
              m.comb_candidate_nms = need(c, "nms_iou", path, "candidates").as<double>();
              m.comb_candidate_max = need(c, "max_candidates", path, "candidates").as<int>();
              if (!m.combined_from_3d || !(m.comb_candidate_nms > 0.0 && m.comb_candidate_nms < 1.0) ||
                m.comb_candidate_max < 1)
              {
                throw ModelFileError("'" + path + "': fields 'candidates.nms_iou' (in (0, 1)) and "
                  "'candidates.max_candidates' (>= 1) go together, with patch_3d candidates only");
              }
            }
          }
          // Files written before the return features existed have no such field: without them.
          const auto flag = [&](const char * key) {
              try {
                return n[key] && n[key].as<bool>();
              } catch (const YAML::Exception &) {
                throw ModelFileError("'" + path + "': field '" + key + "' must be true or false");
              }
            };
          const bool with_returns = flag("return_features");
          if (comb) {
            m.refine_boxes = flag("boxes_from_returns");
            if (m.refine_boxes && !with_returns) {
              throw ModelFileError("'" + path + "': field 'boxes_from_returns' needs 'return_features: true' (both "
                "read the scanner depth)");
            }
          }
          (comb ? m.comb_returns : m.f3d_returns) = with_returns;
          const Eigen::Index want = kNumFeatures3d + (with_returns ? kNumReturnFeatures : 0) +
            (comb ? (m.combined_uses_3d ? 2 : 1) : 0);
          if (lr.inputs() != want) {
            throw ModelFileError("'" + path + "': field 'logistic.mean' must hold " + std::to_string(want) +
              " numbers (one per input)");
          }
          (comb ? m.combined : m.features_3d) = std::move(lr);
          (comb ? m.has_comb : m.has_f3d) = true;
        }
      } catch (const std::invalid_argument & e) {
        throw ModelFileError("'" + path + "': " + e.what());
      } catch (const YAML::Exception & e) {
        throw ModelFileError("'" + path + "': bad value: " + e.what());
      }
    }
    if ((m.has_f3d || (m.has_comb && !m.combined_from_3d)) && !m.has_2d) {
      throw ModelFileError("'" + mpath + "': class '" + cls +
        "': features_3d / combined need the patch_2d model (their candidate windows)");
    }
    if (m.has_comb && (m.combined_uses_3d || m.combined_from_3d) && !m.has_3d) {
      throw ModelFileError("'" + mpath + "': class '" + cls + "': combined (" +
        (m.combined_from_3d ? "patch_3d candidates" : "uses_patch_3d") + ") needs the patch_3d model");
    }
    for (const auto & [from_3d, raw] : candidate_raw) {
      const PatchModel & source = from_3d ? m.patch_3d : m.patch_2d;
      if ((from_3d ? m.has_3d : m.has_2d) && raw != source.raw_scores) {
        throw ModelFileError("'" + mpath + "': class '" + cls + "': the candidates' score convention of features_3d / "
          "combined (" + (raw ? kRawScore : kCalibratedScore) + ") differs from the " +
          (from_3d ? "patch_3d" : "patch_2d") + " model's");
      }
    }
    m.prepare();
    set.impl_->classes.push_back(std::move(m));
  }
  return set;
}

}  // namespace mantis::detection
