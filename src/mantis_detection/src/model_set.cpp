#include "mantis_detection/model_set.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "mantis_detection/patch_detector.hpp"
#include "mantis_detection/scene_dataset.hpp"

namespace mantis::detection
{

namespace
{

namespace fs = std::filesystem;

constexpr const char * kManifestFormat = "mantis_detection_models/1";
constexpr const char * kClassModelFormat = "mantis_detection_class_model/1";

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

struct ClassModel
{
  std::string name;
  PatchDetector patch_2d;
  PatchDetector patch_3d;
  PatchDetector candidates;            ///< patch_2d, detection-time params for candidate windows
  LogisticRegression calib_2d;         ///< [score] -> P(object)
  LogisticRegression calib_3d;
  LogisticRegression features_3d;      ///< [3-D features]
  LogisticRegression combined;         ///< [patch_2d score, 3-D features]
  int candidates_per_image = 40;
  bool has_2d = false;
  bool has_3d = false;
  bool has_f3d = false;
  bool has_comb = false;
};

PatchDetector candidate_detector(const PatchDetector & d2, int per_image)
{
  PatchDetectorParams p = d2.params();
  p.score_threshold = -std::numeric_limits<double>::max();
  p.max_detections = per_image;
  return PatchDetector::with_params(d2, p);
}

Eigen::VectorXd one(double v)
{
  Eigen::VectorXd x(1);
  x[0] = v;
  return x;
}

void check_scene(const SceneInput & s, bool need_depth)
{
  if (s.image.empty() || (s.image.type() != CV_8UC3 && s.image.type() != CV_8UC1)) {
    throw std::invalid_argument("ModelSet::detect: image must be CV_8UC3 or CV_8UC1");
  }
  if (need_depth && (s.depth.type() != CV_32FC1 || s.depth.size() != s.image.size())) {
    throw std::invalid_argument("ModelSet::detect: depth must be CV_32FC1 of the image's size");
  }
  if (!(s.intrinsics.fx > 0.0) || !(s.intrinsics.fy > 0.0)) {
    throw std::invalid_argument("ModelSet::detect: intrinsics need fx > 0 and fy > 0");
  }
}

/// Scores of candidate windows by a 3-D logistic model.
std::vector<ClassDetection> rescore(const ClassModel & m, const SceneInput & s, bool with_2d)
{
  const auto cands = m.candidates.detect(s.image, cv::Mat(), s.intrinsics.fx, s.intrinsics.fy);
  std::vector<ClassDetection> out;
  for (const auto & c : cands) {
    const auto f = compute_features3d(s.depth, c.box, s.intrinsics, s.floor,
      support_plane(s.depth, c.box, s.intrinsics, s.planes));
    const LogisticRegression & lr = with_2d ? m.combined : m.features_3d;
    const double v = lr.decision(with_2d ? combine_features(c.score, f) : f);
    out.push_back(ClassDetection{m.name, c.box, sigmoid(v), v});
  }
  std::sort(out.begin(), out.end(), [](const auto & a, const auto & b) {return a.score > b.score;});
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

void write_text(const std::string & path, const std::string & text)
{
  std::ofstream f(path);
  f << text;
  if (!f) {
    throw std::runtime_error("cannot write '" + path + "'");
  }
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
    max_mining_scenes < 0 || max_calibration_scenes < 0)
  {
    fail("counts: num_patches, boost_rounds, negatives_per_image, stride, candidates_per_image >= 1; others >= 0");
  }
  if (!(scale_step > 1.0)) {
    fail("scale_step must be > 1");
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

const ModelManifest & ModelSet::manifest() const
{
  return impl_->manifest;
}

ModelManifest & ModelSet::manifest()
{
  return impl_->manifest;
}

std::vector<ClassDetection> ModelSet::detect(const SceneInput & scene, const std::string & detector) const
{
  const auto & names = detector_names();
  if (std::find(names.begin(), names.end(), detector) == names.end()) {
    throw std::invalid_argument("ModelSet::detect: unknown detector '" + detector +
      "' (expected patch_2d, patch_3d, features_3d or combined)");
  }
  check_scene(scene, detector != "patch_2d");
  std::vector<ClassDetection> out;
  for (const auto & m : impl_->classes) {
    std::vector<ClassDetection> d;
    if (detector == "patch_2d" || detector == "patch_3d") {
      const bool three = detector == "patch_3d";
      if (three ? !m.has_3d : !m.has_2d) {
        throw std::invalid_argument("ModelSet::detect: class '" + m.name + "' has no " + detector + " model");
      }
      const PatchDetector & pd = three ? m.patch_3d : m.patch_2d;
      const LogisticRegression & cal = three ? m.calib_3d : m.calib_2d;
      for (const auto & x : pd.detect(scene.image, three ? scene.depth : cv::Mat(), scene.intrinsics.fx,
        scene.intrinsics.fy))
      {
        d.push_back(ClassDetection{m.name, x.box, cal.probability(one(x.score)), x.score});
      }
    } else {
      const bool comb = detector == "combined";
      if (comb ? !m.has_comb : !m.has_f3d) {
        throw std::invalid_argument("ModelSet::detect: class '" + m.name + "' has no " + detector + " model");
      }
      d = rescore(m, scene, comb);
    }
    out.insert(out.end(), d.begin(), d.end());
  }
  return out;
}

ModelSet ModelSet::train(const std::vector<SceneRecord> & scenes, const ModelTrainingParams & params,
  std::vector<ClassTrainingLog> * log)
{
  params.validate();
  if (scenes.empty()) {
    throw std::invalid_argument("ModelSet::train: no training scenes");
  }
  for (const auto & s : scenes) {
    if (s.image.empty() || s.depth.type() != CV_32FC1 || s.depth.size() != s.image.size()) {
      throw std::invalid_argument("ModelSet::train: scene " + std::to_string(s.id) +
        " lacks a colour image or a CV_32FC1 depth image of its size");
    }
  }
  ModelSet set;
  std::uint64_t class_seed = params.seed;
  for (const auto & cls : params.classes) {
    const auto t0 = std::chrono::steady_clock::now();
    ClassModel m;
    m.name = cls;
    m.candidates_per_image = params.candidates_per_image;
    // Training images with this class's usable boxes; statistics of the boxes.
    std::vector<TrainingImage> images;
    std::vector<std::vector<Box>> all_boxes;  // every label of the class, for matching
    std::vector<double> aspects, widths, metric_w, metric_h;
    for (const auto & s : scenes) {
      TrainingImage ti{s.image, s.depth, s.intrinsics.fx, s.intrinsics.fy, {}};
      std::vector<Box> all;
      for (const auto & l : s.labels) {
        if (l.class_name != cls) {
          continue;
        }
        all.push_back(l.box);
        if (l.difficult || (params.skip_truncated && l.truncated) || !(l.box.w >= 4.0) || !(l.box.h >= 4.0)) {
          continue;
        }
        ti.objects.push_back(l.box);
        aspects.push_back(l.box.h / l.box.w);
        widths.push_back(l.box.w);
        const double z = median_depth(s.depth, l.box);
        if (std::isfinite(z)) {
          metric_w.push_back(l.box.w * z / s.intrinsics.fx);
          metric_h.push_back(l.box.h * z / s.intrinsics.fy);
        }
      }
      images.push_back(std::move(ti));
      all_boxes.push_back(std::move(all));
    }
    if (widths.size() < 3) {
      throw std::invalid_argument("ModelSet::train: class '" + cls + "' has " + std::to_string(widths.size()) +
        " usable labels (need at least 3)");
    }
    PatchDetectorParams p;
    p.class_name = cls;
    const double aspect = std::clamp(percentile(aspects, 0.5), 0.4, 2.5);
    const int ww = std::clamp(static_cast<int>(std::lround(std::sqrt(params.window_area / aspect))), 12, 48);
    const int wh = std::clamp(static_cast<int>(std::lround(ww * aspect)), 12, 48);
    p.window = cv::Size(ww, wh);
    p.dictionary.num_patches = params.num_patches;
    p.dictionary.seed = class_seed;
    p.boost.rounds = params.boost_rounds;
    p.jitter_copies = params.jitter_copies;
    p.negatives_per_image = params.negatives_per_image;
    p.hard_negative_rounds = params.hard_negative_rounds;
    p.hard_negatives_per_image = params.hard_negatives_per_image;
    p.max_mining_images = params.max_mining_scenes;
    p.stride = params.stride;
    p.scale_step = params.scale_step;
    p.max_scale = std::min(1.5, ww / std::max(4.0, percentile(widths, 0.03)));
    p.min_scale = std::min(p.max_scale, ww / percentile(widths, 0.97));
    p.score_threshold = -1.5;
    p.max_detections = 50;
    p.seed = class_seed;
    p.pruning.min_width = 0.8 * percentile(metric_w, 0.02);
    p.pruning.max_width = 1.25 * percentile(metric_w, 0.98);
    p.pruning.min_height = 0.8 * percentile(metric_h, 0.02);
    p.pruning.max_height = 1.25 * percentile(metric_h, 0.98);
    TrainingReport r2;
    TrainingReport r3;
    p.use_depth = false;
    m.patch_2d = PatchDetector::train(images, p, &r2);
    p.use_depth = true;
    p.seed = class_seed + 1;
    p.dictionary.seed = class_seed + 1;
    m.patch_3d = PatchDetector::train(images, p, &r3);
    m.has_2d = m.has_3d = true;
    m.candidates = candidate_detector(m.patch_2d, params.candidates_per_image);

    // Calibration of both patch detectors and the 3-D logistic models, from their detections on
    // the training scenes (a detection is positive when IoU > 0.5 with a label of the class).
    Eigen::MatrixXd s2(0, 1);
    Eigen::MatrixXd s3(0, 1);
    std::vector<int> y2, y3, yc;
    std::vector<Eigen::VectorXd> f3, fc;
    std::vector<double> v2, v3;
    const std::size_t n_cal = params.max_calibration_scenes > 0 ?
      std::min(scenes.size(), static_cast<std::size_t>(params.max_calibration_scenes)) : scenes.size();
    for (std::size_t j = 0; j < n_cal; ++j) {
      const std::size_t i = j * scenes.size() / n_cal;
      const SceneInput in = scenes[i].input();
      for (const auto & d : m.candidates.detect(in.image, cv::Mat(), in.intrinsics.fx, in.intrinsics.fy)) {
        const int lab = matches_any(d.box, all_boxes[i]) ? 1 : 0;
        const auto f = compute_features3d(in.depth, d.box, in.intrinsics, in.floor,
          support_plane(in.depth, d.box, in.intrinsics, in.planes));
        f3.push_back(f);
        fc.push_back(combine_features(d.score, f));
        yc.push_back(lab);
        if (d.score > m.patch_2d.params().score_threshold) {
          v2.push_back(d.score);
          y2.push_back(lab);
        }
      }
      for (const auto & d : m.patch_3d.detect(in.image, in.depth, in.intrinsics.fx, in.intrinsics.fy)) {
        v3.push_back(d.score);
        y3.push_back(matches_any(d.box, all_boxes[i]) ? 1 : 0);
      }
    }
    auto fit = [&cls](LogisticRegression & lr, const std::vector<Eigen::VectorXd> & rows, const std::vector<int> & y,
      const char * what) {
        if (rows.empty() || std::count(y.begin(), y.end(), 1) == 0 || std::count(y.begin(), y.end(), 0) == 0) {
          throw std::invalid_argument("ModelSet::train: class '" + cls + "': " + what +
            " calibration needs positive and negative training detections");
        }
        Eigen::MatrixXd x(static_cast<Eigen::Index>(rows.size()), rows.front().size());
        for (std::size_t k = 0; k < rows.size(); ++k) {
          x.row(static_cast<Eigen::Index>(k)) = rows[k].transpose();
        }
        lr.fit(x, y);
      };
    std::vector<Eigen::VectorXd> r2v, r3v;
    for (double v : v2) {
      r2v.push_back(one(v));
    }
    for (double v : v3) {
      r3v.push_back(one(v));
    }
    fit(m.calib_2d, r2v, y2, "patch_2d");
    fit(m.calib_3d, r3v, y3, "patch_3d");
    fit(m.features_3d, f3, yc, "features_3d");
    fit(m.combined, fc, yc, "combined");
    m.has_f3d = m.has_comb = true;
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    set.impl_->manifest.training_seconds[cls] = secs;
    if (log != nullptr) {
      log->push_back(ClassTrainingLog{cls, r2.positives, secs, r2.final_patches, r3.final_patches});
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
        const bool three = d == "patch_3d";
        e << YAML::Key << "calibration" << YAML::Value << YAML::Load((three ? m.calib_3d : m.calib_2d).to_yaml());
        e << YAML::Key << "patch_detector" << YAML::Value << YAML::Load((three ? m.patch_3d : m.patch_2d).to_yaml());
      } else {
        e << YAML::Key << "candidates" << YAML::Value << YAML::BeginMap;
        e << YAML::Key << "detector" << YAML::Value << "patch_2d";
        e << YAML::Key << "per_image" << YAML::Value << m.candidates_per_image;
        e << YAML::EndMap;
        e << YAML::Key << "features" << YAML::Value << (d == "combined" ?
          "[patch_2d score, 3-D features]" : "[3-D features]");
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
    if (need(root, "format", mpath, "top level").as<std::string>() != kManifestFormat) {
      throw ModelFileError("'" + mpath + "': field 'format' must be " + std::string(kManifestFormat));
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
        if (need(n, "format", path, "top level").as<std::string>() != kClassModelFormat ||
          need(n, "class", path, "top level").as<std::string>() != cls ||
          need(n, "detector", path, "top level").as<std::string>() != det)
        {
          throw ModelFileError("'" + path + "': fields 'format', 'class', 'detector' must be " +
            std::string(kClassModelFormat) + ", " + cls + ", " + det);
        }
        if (det == "patch_2d" || det == "patch_3d") {
          const bool three = det == "patch_3d";
          PatchDetector pd = PatchDetector::from_yaml(YAML::Dump(need(n, "patch_detector", path, "top level")));
          if (pd.params().use_depth != three || pd.params().class_name != cls) {
            throw ModelFileError("'" + path + "': field 'patch_detector.params': use_depth must be " +
              std::string(three ? "true" : "false") + " and class_name " + cls);
          }
          LogisticRegression cal = LogisticRegression::from_yaml(YAML::Dump(need(n, "calibration", path, "top level")));
          if (cal.weights().size() != 1) {
            throw ModelFileError("'" + path + "': field 'calibration' must have one weight");
          }
          (three ? m.patch_3d : m.patch_2d) = std::move(pd);
          (three ? m.calib_3d : m.calib_2d) = std::move(cal);
          (three ? m.has_3d : m.has_2d) = true;
        } else {
          const YAML::Node c = need(n, "candidates", path, "top level");
          m.candidates_per_image = need(c, "per_image", path, "candidates").as<int>();
          if (m.candidates_per_image < 1) {
            throw ModelFileError("'" + path + "': field 'candidates.per_image' must be >= 1");
          }
          LogisticRegression lr = LogisticRegression::from_yaml(YAML::Dump(need(n, "logistic", path, "top level")));
          const bool comb = det == "combined";
          const Eigen::Index want = kNumFeatures3d + (comb ? 1 : 0);
          if (lr.weights().size() != want) {
            throw ModelFileError("'" + path + "': field 'logistic.weights' must hold " + std::to_string(want) +
              " numbers");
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
    if ((m.has_f3d || m.has_comb) && !m.has_2d) {
      throw ModelFileError("'" + mpath + "': class '" + cls +
        "': features_3d / combined need the patch_2d model (their candidate windows)");
    }
    if (m.has_2d) {
      m.candidates = candidate_detector(m.patch_2d, m.candidates_per_image);
    }
    set.impl_->classes.push_back(std::move(m));
  }
  return set;
}

}  // namespace mantis::detection
