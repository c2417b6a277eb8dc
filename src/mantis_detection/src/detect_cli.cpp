// mantis-detect: detection tools.
//   dataset  simulated desk scenes through the real scanner and fusion code (DATASET_FORMAT.md)
//   import   check an external dataset in the same JSON + PNG layout and summarise it
//   eval     score detections against ground truth (PASCAL VOC 2007 rules: IoU > 0.5, 11-point
//            AP, maximum F1)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mantis_detection/dataset_io.hpp"
#include "mantis_detection/cascade_detector.hpp"
#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/model_set.hpp"
#include "mantis_detection/scene_dataset.hpp"
#include "mantis_detection/sim_dataset.hpp"

#include "file_io.hpp"

namespace
{

using namespace mantis::detection;

std::string command_line(int argc, char ** argv)
{
  std::string s = "mantis detect";
  for (int i = 1; i < argc; ++i) {
    s += " ";
    s += argv[i];
  }
  return s;
}

int run_dataset(const std::string & definition, SimDatasetParams p, const std::string & out,
  const std::string & cmd)
{
  SceneDatasetInfo info;
  info.generator = kSimDeskGeneratorVersion;
  info.command = cmd;
  if (!definition.empty()) {
    const DatasetDefinition d = load_dataset_definition(definition);
    d.params.validate();
    const int threads = p.threads;
    p = d.params;
    p.threads = threads;
    info.definition = d.name;
    info.description = d.description;
  } else {
    info.description = "simulated desk scenes, seed " + std::to_string(p.seed) + ", " +
      std::to_string(p.scenes) + " scenes";
  }
  p.validate();
  const auto t0 = std::chrono::steady_clock::now();
  generate_sim_dataset(p, out, info, [&](int done, int total, double s) {
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "scene %d/%d: %.1f s (total %.0f s, about %.0f s left)\n", done, total, s, el,
        el / done * (total - done));
    });
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "wrote %d scenes to %s in %.1f s (%.2f s per scene)\n", p.scenes, out.c_str(), el,
    el / p.scenes);
  return 0;
}

int run_import(const std::string & folder, bool json)
{
  LoadOptions lo;
  lo.scanner_depth = true;
  lo.normals = true;
  lo.plane_labels = true;
  const SceneDataset ds = load_scene_dataset(folder, lo);
  std::map<std::string, int> count;
  std::map<std::string, int> difficult;
  int with_depth = 0;
  int with_floor = 0;
  for (const auto & s : ds.scenes) {
    with_depth += s.depth.empty() ? 0 : 1;
    for (const auto & p : s.planes) {
      if (p.is_floor) {
        ++with_floor;
        break;
      }
    }
    for (const auto & l : s.labels) {
      ++count[l.class_name];
      difficult[l.class_name] += l.difficult ? 1 : 0;
    }
  }
  if (json) {
    std::ostringstream o;
    o << "{\"scenes\": " << ds.scenes.size() << ", \"with_depth\": " << with_depth << ", \"with_floor\": " <<
      with_floor << ", \"labels\": {";
    bool first = true;
    for (const auto & [c, n] : count) {
      o << (first ? "" : ", ") << "\"" << c << "\": {\"count\": " << n << ", \"difficult\": " << difficult[c] << "}";
      first = false;
    }
    o << "}}";
    std::cout << o.str() << "\n";
  } else {
    std::printf("dataset %s: %zu scenes, %d with depth, %d with a floor plane\n", folder.c_str(),
      ds.scenes.size(), with_depth, with_floor);
    for (const auto & [c, n] : count) {
      std::printf("  %-10s %5d labels (%d difficult)\n", c.c_str(), n, difficult[c]);
    }
    if (with_depth < static_cast<int>(ds.scenes.size())) {
      std::printf("  note: scenes without depth_file can train and run only patch_2d\n");
    }
  }
  return 0;
}


std::vector<std::string> split_list(const std::string & s)
{
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) {
      out.push_back(item);
    }
  }
  return out;
}

using DetectorResults = std::vector<std::pair<std::string, std::map<std::string, ClassEvaluation>>>;

/// Precision-recall curves of several detectors of one class on one plot (OpenCV drawing).
void draw_pr(const std::string & path, const std::string & cls, const DetectorResults & results)
{
  const int w = 640;
  const int h = 520;
  const int x0 = 70;
  const int y0 = 30;
  const int pw = 540;
  const int ph = 420;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i <= 10; ++i) {
    const int gx = x0 + pw * i / 10;
    const int gy = y0 + ph - ph * i / 10;
    cv::line(img, {gx, y0}, {gx, y0 + ph}, cv::Scalar(225, 225, 225), 1);
    cv::line(img, {x0, gy}, {x0 + pw, gy}, cv::Scalar(225, 225, 225), 1);
    char t[16];
    std::snprintf(t, sizeof(t), "%.1f", i / 10.0);
    cv::putText(img, t, {gx - 10, y0 + ph + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, t, {x0 - 32, gy + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
  }
  cv::rectangle(img, {x0, y0}, {x0 + pw, y0 + ph}, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, "recall", {x0 + pw / 2 - 20, h - 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, "precision", {5, y0 - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, "precision-recall: " + cls, {x0 + 150, y0 - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.55,
    cv::Scalar(0, 0, 0), 1);
  const cv::Scalar colours[] = {{200, 0, 0}, {0, 0, 220}, {0, 150, 0}, {0, 140, 255}, {140, 0, 140},
    {120, 120, 0}, {90, 90, 90}};
  int k = 0;
  for (const auto & [det, res] : results) {
    const auto it = res.find(cls);
    if (it == res.end()) {
      continue;
    }
    const cv::Scalar c = colours[k % 7];
    std::vector<cv::Point> pts;
    for (const auto & p : it->second.curve) {
      pts.emplace_back(x0 + static_cast<int>(std::lround(p.recall * pw)),
        y0 + ph - static_cast<int>(std::lround(p.precision * ph)));
    }
    if (pts.size() >= 2) {
      cv::polylines(img, pts, false, c, 2, cv::LINE_AA);
    }
    if (k == 0) {
      cv::rectangle(img, {x0 + 5, y0 + ph - 165}, {x0 + 300, y0 + ph - 165 + 20 * static_cast<int>(results.size()) + 8},
        cv::Scalar(255, 255, 255), cv::FILLED);
      cv::rectangle(img, {x0 + 5, y0 + ph - 165}, {x0 + 300, y0 + ph - 165 + 20 * static_cast<int>(results.size()) + 8},
        cv::Scalar(160, 160, 160), 1);
    }
    char t[128];
    std::snprintf(t, sizeof(t), "%s  AP %.3f  F1 %.3f", det.c_str(), it->second.average_precision, it->second.max_f1);
    cv::line(img, {x0 + 10, y0 + ph - 150 + 20 * k}, {x0 + 40, y0 + ph - 150 + 20 * k}, c, 2);
    cv::putText(img, t, {x0 + 48, y0 + ph - 146 + 20 * k}, cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1);
    ++k;
  }
  if (!cv::imwrite(path, img)) {
    throw std::runtime_error("cannot write '" + path + "'");
  }
}

void print_table(const DetectorResults & results, const std::vector<std::string> & classes)
{
  std::printf("%-10s %-20s %8s %8s %6s %6s %6s\n", "class", "detector", "AP", "max F1", "GT", "dets", "TP");
  for (const auto & cls : classes) {
    for (const auto & [det, res] : results) {
      const auto it = res.find(cls);
      if (it == res.end()) {
        continue;
      }
      const auto & r = it->second;
      std::printf("%-10s %-20s %8.3f %8.3f %6d %6d %6d\n", cls.c_str(), det.c_str(), r.average_precision,
        r.max_f1, r.num_ground_truth, r.num_detections, r.true_positives);
    }
  }
}

double seconds_since(std::chrono::steady_clock::time_point t0)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Training knobs shared by `train` and `eval --folds` (defaults: ModelTrainingParams's).
struct TrainingKnobs
{
  int aspect_clusters = ModelTrainingParams{}.aspect_clusters.max_clusters;
  int cross_fit_folds = ModelTrainingParams{}.cross_fit_folds;
  int max_mining_scenes = ModelTrainingParams{}.max_mining_scenes;
  int max_calibration_scenes = ModelTrainingParams{}.max_calibration_scenes;
  double share_factor = ModelTrainingParams{}.aspect_clusters.share_factor;
  double aspect_spread = ModelTrainingParams{}.aspect_clusters.max_spread;
  double scale_step = ModelTrainingParams{}.scale_step;
  int num_patches = ModelTrainingParams{}.num_patches;
  int boost_rounds = ModelTrainingParams{}.boost_rounds;
  std::vector<int> cascade_stumps = ModelTrainingParams{}.cascade_stumps;
  bool no_cascade = false;
  double cascade_keep = ModelTrainingParams{}.cascade_keep;
  double box_vote_iou = ModelTrainingParams{}.box_vote_iou;
  double box_vote_scale = ModelTrainingParams{}.box_vote_scale;
  double combined_candidate_nms = ModelTrainingParams{}.combined_candidate_nms;
  int combined_candidate_max = ModelTrainingParams{}.combined_candidate_max;
  int jitter_copies = ModelTrainingParams{}.jitter_copies;
  double border_overhang = ModelTrainingParams{}.border_overhang;
  double negative_max_iou = ModelTrainingParams{}.negative_max_iou;
  int truncation_copies = ModelTrainingParams{}.truncation_copies;
  int hard_negative_rounds = ModelTrainingParams{}.hard_negative_rounds;
  int hard_negatives_per_image = ModelTrainingParams{}.hard_negatives_per_image;
  bool include_truncated = !ModelTrainingParams{}.skip_truncated;
  bool combined_uses_3d = ModelTrainingParams{}.combined_uses_patch_3d;
  bool squared_3d = ModelTrainingParams{}.squared_3d_features;
  bool return_features = ModelTrainingParams{}.return_features;
  bool return_boxes = ModelTrainingParams{}.refine_boxes_from_returns;
  bool no_return_channel = ModelTrainingParams{}.no_return_channel;
  std::string combined_candidates = ModelTrainingParams{}.combined_candidates;
};

void add_knobs(CLI::App * app, TrainingKnobs & k)
{
  app->add_option("--aspect-clusters", k.aspect_clusters,
    "most aspect sub-models per class (1 = one fixed-aspect window per class)")->capture_default_str()
    ->check(CLI::PositiveNumber);
  app->add_option("--cross-fit-folds", k.cross_fit_folds,
    "folds of the cross-fitting of the patch calibrations, features_3d and combined (0 = fit on the training "
    "scenes' own scores)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--max-mining-scenes", k.max_mining_scenes,
    "hard-negative mining looks at most at this many training scenes (0 = all)")->capture_default_str()
    ->check(CLI::NonNegativeNumber);
  app->add_option("--calibration-scenes", k.max_calibration_scenes,
    "the score calibrations and the features_3d / combined fits look at most at this many training scenes "
    "(evenly spaced; 0 = all)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--aspect-spread", k.aspect_spread,
    "a class gets one aspect sub-model per this factor of spread between its boxes' 10th and 90th percentile "
    "aspects (up to --aspect-clusters)")->capture_default_str()->check(CLI::Range(1.01, 10.0));
  app->add_option("--scale-step", k.scale_step,
    "the detectors' image pyramid: scale factor between levels (stored in the models; a larger step is "
    "faster and localises coarser)")->capture_default_str()->check(CLI::Range(1.01, 2.0));
  app->add_option("--aspect-share", k.share_factor,
    "a box also trains the sub-model of another aspect group within this aspect factor (1 = off)")
    ->capture_default_str()->check(CLI::Range(1.0, 10.0));
  app->add_option("--num-patches", k.num_patches, "initial dictionary patches per sub-model")->capture_default_str()
    ->check(CLI::PositiveNumber);
  app->add_option("--boost-rounds", k.boost_rounds, "Gentle Boost rounds")->capture_default_str()
    ->check(CLI::PositiveNumber);
  app->add_option("--cascade-stumps", k.cascade_stumps,
    "soft cascade checkpoints, comma-separated stump counts: after each, a window whose partial "
    "sum is below what --cascade-keep of the training positives reach is dropped before the patches only later "
    "stumps read are computed for it (faster detection; scores of the windows that pass are unchanged)")
    ->delimiter(',')->capture_default_str()->check(CLI::PositiveNumber);
  app->add_flag("--no-cascade", k.no_cascade, "train the patch detectors without a soft cascade (every window "
    "gets every patch)");
  app->add_option("--cascade-keep", k.cascade_keep,
    "fraction of the training positives still in the sum that each cascade checkpoint lets through (sets its "
    "threshold)")->capture_default_str()->check(CLI::Range(0.5, 1.0));
  app->add_option("--combined-candidate-nms", k.combined_candidate_nms,
    "combined rescores the patch_3d sub-models' detections taken with this NMS IoU (so a box at another scale or "
    "shift over the same object is rescored too), then applies patch_3d's NMS; 0 = patch_3d's own detections")
    ->capture_default_str()->check(CLI::Range(0.0, 0.95));
  app->add_option("--combined-candidate-max", k.combined_candidate_max,
    "at most this many such candidates per sub-model and scene")->capture_default_str()
    ->check(CLI::PositiveNumber);
  app->add_option("--box-vote-iou", k.box_vote_iou,
    "box voting: each detection's box becomes the score-weighted mean of the windows that overlap it by at least "
    "this IoU (0 = the best window's box as it is)")->capture_default_str()->check(CLI::Range(0.0, 0.95));
  app->add_option("--box-vote-scale", k.box_vote_scale,
    "box voting: a window scoring this much (boosted score units) below the detection weighs 1/e as much")
    ->capture_default_str()->check(CLI::PositiveNumber);
  app->add_option("--jitter-copies", k.jitter_copies, "extra jittered positives per box")->capture_default_str()
    ->check(CLI::NonNegativeNumber);
  app->add_option("--border-overhang", k.border_overhang,
    "windows also hang over the image's left and right borders by up to this fraction of their width, so objects "
    "the image cuts off are found (0 = windows inside the image only)")->capture_default_str()
    ->check(CLI::Range(0.0, 0.5));
  app->add_option("--negative-max-iou", k.negative_max_iou,
    "random and hard negatives overlap no box of the class by more than this IoU (above 0.3, windows on part of "
    "an object or with too much context become negatives)")->capture_default_str()->check(CLI::Range(0.0, 0.499));
  app->add_option("--truncation-copies", k.truncation_copies,
    "extra positives per box cut by a virtual image border at a random side (for --border-overhang; none with "
    "--border-overhang 0)")
    ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--hard-negative-rounds", k.hard_negative_rounds, "hard-negative mining rounds")
    ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_option("--hard-negatives-per-image", k.hard_negatives_per_image, "hard negatives per mined scene")
    ->capture_default_str()->check(CLI::NonNegativeNumber);
  app->add_flag("--include-truncated,!--skip-truncated", k.include_truncated,
    "use labels truncated by the image border as positives too")->capture_default_str();
  app->add_option("--combined-candidates", k.combined_candidates,
    "combined rescores the detections of patch_3d (with their score and the 3-D features) or the candidates of "
    "patch_2d (with their score, the window's patch_3d score and the 3-D features)")->capture_default_str()
    ->check(CLI::IsMember({"patch_3d", "patch_2d"}));
  app->add_flag("!--combined-2d-only", k.combined_uses_3d,
    "with --combined-candidates patch_2d: combined takes the patch_2d score and the 3-D features only (default: "
    "also the window's patch_3d score)");
  app->add_flag("!--linear-3d", k.squared_3d,
    "features_3d and combined are linear in the 3-D features (default: each feature also enters squared, so a "
    "band of metric size or height is learnable)");
  app->add_flag("!--no-return-features", k.return_features,
    "features_3d and combined do without the return features (default: with them when every training scene has "
    "its scanner depth: where the laser got no return in and around the window, as on dark objects)");
  app->add_flag("!--no-return-boxes", k.return_boxes,
    "combined's boxes are never moved towards the no-return region they lie on (default: for each class whose "
    "patch_3d detections on the calibration scenes localise better so; with the return features only)");
  app->add_flag("--silhouette-patches", k.no_return_channel,
    "patch_3d's dictionaries of a laser-dark class (the median of its boxes has no laser return on over half its "
    "central half) also draw patches from the scanner's no-return mask: the silhouettes of dark objects, whose fused "
    "depth is the MRF's fill (needs every training scene's scanner depth; off by default: on the benchmark it raises "
    "the stapler's combined AP for both seeds tried, on the generalisation set it lowered it for one of them)");
}

/// Drops the first `skip` scenes, then keeps at most `max` (0 = all).
void select_scenes(SceneDataset & ds, int skip, int max)
{
  const auto n = static_cast<int>(ds.scenes.size());
  if (skip >= n) {
    throw std::invalid_argument("--skip-scenes " + std::to_string(skip) + " leaves no scene (the dataset has " +
      std::to_string(n) + ")");
  }
  ds.scenes.erase(ds.scenes.begin(), ds.scenes.begin() + skip);
  if (max > 0 && static_cast<int>(ds.scenes.size()) > max) {
    ds.scenes.resize(static_cast<std::size_t>(max));
  }
}

struct TrainOptions
{
  std::string dataset;
  std::string out;
  std::string classes = "mug,cup,stapler";
  std::uint64_t seed = 1;
  int skip_scenes = 0;
  int max_scenes = 0;
  TrainingKnobs knobs;
  std::string figures_definition;
  std::uint64_t figures_seed = 0;
  int figures_scenes = 0;
};

ModelTrainingParams training_params(const std::string & classes, std::uint64_t seed, const TrainingKnobs & k)
{
  ModelTrainingParams p;
  p.classes = split_list(classes);
  p.seed = seed;
  p.aspect_clusters.max_clusters = k.aspect_clusters;
  p.cross_fit_folds = k.cross_fit_folds;
  p.max_mining_scenes = k.max_mining_scenes;
  p.max_calibration_scenes = k.max_calibration_scenes;
  p.aspect_clusters.share_factor = k.share_factor;
  p.aspect_clusters.max_spread = k.aspect_spread;
  p.scale_step = k.scale_step;
  p.num_patches = k.num_patches;
  p.boost_rounds = k.boost_rounds;
  p.cascade_stumps = k.no_cascade ? std::vector<int>{} : k.cascade_stumps;
  p.cascade_keep = k.cascade_keep;
  p.box_vote_iou = k.box_vote_iou;
  p.box_vote_scale = k.box_vote_scale;
  p.combined_candidate_nms = k.combined_candidate_nms;
  p.combined_candidate_max = k.combined_candidate_max;
  p.jitter_copies = k.jitter_copies;
  p.border_overhang = k.border_overhang;
  p.negative_max_iou = k.negative_max_iou;
  p.truncation_copies = k.border_overhang > 0.0 ? k.truncation_copies : 0;
  p.hard_negative_rounds = k.hard_negative_rounds;
  p.hard_negatives_per_image = k.hard_negatives_per_image;
  p.skip_truncated = !k.include_truncated;
  p.combined_uses_patch_3d = k.combined_uses_3d;
  p.squared_3d_features = k.squared_3d;
  p.return_features = k.return_features;
  p.refine_boxes_from_returns = k.return_boxes;
  p.no_return_channel = k.no_return_channel;
  p.combined_candidates = k.combined_candidates;
  return p;
}

/// Evaluates `models` on `scenes`, every detector; fills `results` in detector order.
DetectorResults evaluate_models(const ModelSet & models, const std::vector<SceneRecord> & scenes)
{
  const auto gt = ground_truth_of(scenes);
  DetectorResults results;
  for (const auto & det : ModelSet::detector_names()) {
    if (!models.has(det)) {
      continue;
    }
    results.emplace_back(det, evaluate(detect_scenes(models, scenes, det), gt));
  }
  return results;
}

int run_train(const TrainOptions & o, const std::string & cmd)
{
  const auto t0 = std::chrono::steady_clock::now();
  LoadOptions lo;
  lo.scanner_depth = true;  // the return features and the no-return channel
  SceneDataset ds = load_scene_dataset(o.dataset, lo);
  select_scenes(ds, o.skip_scenes, o.max_scenes);
  std::fprintf(stderr, "loaded %zu scenes from %s in %.1f s; training...\n", ds.scenes.size(), o.dataset.c_str(),
    seconds_since(t0));
  std::vector<ClassTrainingLog> log;
  ModelSet models = ModelSet::train(ds.scenes, training_params(o.classes, o.seed, o.knobs), &log,
    [t0](const std::string & stage) {std::fprintf(stderr, "[%6.0f s] %s\n", seconds_since(t0), stage.c_str());});
  for (const auto & l : log) {
    std::string aspects;
    for (const double a : l.sub_model_aspects) {
      char t[16];
      std::snprintf(t, sizeof(t), "%s%.2f", aspects.empty() ? "" : " ", a);
      aspects += t;
    }
    std::fprintf(stderr, "class %-8s %4d positives, %3d / %3d patches (2-D / 3-D), %zu sub-model(s) of aspect %s, "
      "trained in %.1f s\n", l.class_name.c_str(), l.positives, l.patches_2d, l.patches_3d, l.sub_model_aspects.size(),
      aspects.c_str(), l.seconds);
  }
  auto & man = models.manifest();
  man.command = cmd;
  man.dataset = o.dataset;
  man.dataset_definition = ds.info.definition;
  if (!o.figures_definition.empty()) {
    // The trained models are kept even if the figure scene set cannot be made.
    models.save(o.out);
    std::fprintf(stderr, "wrote %s (without figures yet)\n", o.out.c_str());
    DatasetDefinition def = load_dataset_definition(o.figures_definition);
    def.params.seed = o.figures_seed;
    def.params.scenes = o.figures_scenes;
    std::fprintf(stderr, "generating the %d-scene figure set (definition %s, seed %llu)...\n", o.figures_scenes,
      def.name.c_str(), static_cast<unsigned long long>(o.figures_seed));
    std::vector<SceneRecord> scenes;
    for (int i = 0; i < def.params.scenes; ++i) {
      scenes.push_back(generate_sim_scene(def.params, i));
    }
    const auto res = evaluate_models(models, scenes);
    man.figures_scene_set = "definition " + def.name + " with seed " + std::to_string(o.figures_seed) + " and " +
      std::to_string(o.figures_scenes) + " scenes (mantis detect dataset --definition " + o.figures_definition +
      " --seed/--scenes overridden)";
    man.figures_definition_file = o.figures_definition;
    man.figures_seed = o.figures_seed;
    man.figures_scenes = o.figures_scenes;
    man.figures_frames = def.params.frames;
    man.figures_world_offices = def.params.world_offices;
    man.figures.clear();
    for (const auto & [det, r] : res) {
      for (const auto & [cls, e] : r) {
        man.figures.push_back(ManifestFigure{cls, det, e.average_precision, e.max_f1});
      }
    }
    print_table(res, models.classes());
  }
  models.save(o.out);
  std::fprintf(stderr, "wrote %s (total %.1f s)\n", o.out.c_str(), seconds_since(t0));
  return 0;
}

struct EvalOptions
{
  std::string dataset;
  std::string models;
  int folds = 5;
  bool json = false;
  std::string pr_out;
  std::string save_detections;
  std::string classes = "mug,cup,stapler";
  std::uint64_t seed = 1;
  bool cascades = true;
  int skip_scenes = 0;
  int max_scenes = 0;
  TrainingKnobs knobs;
};

int run_eval_dataset(const EvalOptions & o)
{
  const auto t0 = std::chrono::steady_clock::now();
  std::optional<ModelSet> given;  // --models
  if (!o.models.empty()) {
    given = ModelSet::load(o.models);
  }
  LoadOptions lo;
  lo.reflectance = o.cascades && !given;
  // For models that read the scanner depth, or for the cross-validation's training of them.
  lo.scanner_depth = given ? given->needs_scanner_depth() : o.knobs.return_features || o.knobs.no_return_channel;
  SceneDataset ds = load_scene_dataset(o.dataset, lo);
  select_scenes(ds, o.skip_scenes, o.max_scenes);
  std::fprintf(stderr, "loaded %zu scenes from %s in %.1f s\n", ds.scenes.size(), o.dataset.c_str(), seconds_since(t0));
  const auto classes = split_list(o.classes);
  std::map<std::string, std::vector<Detection>> dets;  // by detector
  if (given) {
    for (const auto & det : ModelSet::detector_names()) {
      if (given->has(det)) {
        dets[det] = detect_scenes(*given, ds.scenes, det);
      }
    }
  } else {
    if (o.folds < 2 || o.folds > static_cast<int>(ds.scenes.size())) {
      throw std::invalid_argument("--folds must be in 2..number of scenes (" + std::to_string(ds.scenes.size()) + ")");
    }
    for (int f = 0; f < o.folds; ++f) {
      std::vector<SceneRecord> train;
      std::vector<SceneRecord> test;
      for (std::size_t i = 0; i < ds.scenes.size(); ++i) {
        (static_cast<int>(i % static_cast<std::size_t>(o.folds)) == f ? test : train).push_back(ds.scenes[i]);
      }
      const auto tf = std::chrono::steady_clock::now();
      const ModelSet models = ModelSet::train(train, training_params(o.classes, o.seed, o.knobs));
      const double train_s = seconds_since(tf);
      for (const auto & det : ModelSet::detector_names()) {
        const auto d = detect_scenes(models, test, det);
        dets[det].insert(dets[det].end(), d.begin(), d.end());
      }
      double cascade_s = 0.0;
      if (o.cascades) {
        const auto tc = std::chrono::steady_clock::now();
        for (const auto & cls : classes) {
          for (const auto & [name, d] : cascade_detections(train, test, cls, o.seed)) {
            dets[name].insert(dets[name].end(), d.begin(), d.end());
          }
        }
        cascade_s = seconds_since(tc);
      }
      std::fprintf(stderr, "fold %d/%d: trained on %zu scenes in %.1f s, cascades %.1f s, tested on %zu (total %.0f s)\n",
        f + 1, o.folds, train.size(), train_s, cascade_s, test.size(), seconds_since(t0));
    }
  }
  const auto gt = ground_truth_of(ds.scenes);
  DetectorResults results;
  const std::vector<std::string> order{"patch_2d", "patch_3d", "features_3d", "combined", "cascade_depth",
    "cascade_reflectance", "cascade_combined"};
  for (const auto & det : order) {
    const auto it = dets.find(det);
    if (it == dets.end()) {
      continue;
    }
    auto r = evaluate(it->second, gt);
    for (auto k = r.begin(); k != r.end();) {
      k = std::find(classes.begin(), classes.end(), k->first) == classes.end() ? r.erase(k) : std::next(k);
    }
    results.emplace_back(det, std::move(r));
  }
  if (!o.save_detections.empty()) {
    std::filesystem::create_directories(o.save_detections);
    for (const auto & [det, d] : dets) {
      const std::string path = (std::filesystem::path(o.save_detections) / ("detections_" + det + ".json")).string();
      write_text(path, detections_to_json(d) + "\n");
      std::fprintf(stderr, "wrote %s (%zu detections)\n", path.c_str(), d.size());
    }
  }
  if (!o.pr_out.empty()) {
    std::filesystem::create_directories(o.pr_out);
    for (const auto & cls : classes) {
      DetectorResults patch(results.begin(), results.begin() + std::min<std::size_t>(4, results.size()));
      const std::string path = (std::filesystem::path(o.pr_out) / ("pr_" + cls + ".png")).string();
      draw_pr(path, cls, patch);
      std::fprintf(stderr, "wrote %s\n", path.c_str());
    }
  }
  if (o.json) {
    std::cout << evaluations_to_json(results) << "\n";
  } else {
    print_table(results, classes);
  }
  std::fprintf(stderr, "evaluation took %.1f s\n", seconds_since(t0));
  return 0;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"Mantis object detection tools (see src/mantis_detection/DATASET_FORMAT.md for file formats)"};
  app.require_subcommand(1);

  auto * eval = app.add_subcommand("eval",
    "Evaluate detections against ground truth: per class 11-point interpolated AP and maximum F1 "
    "(a detection is a true positive when IoU > 0.5 with an unmatched same-class box)");
  std::string det_path;
  std::string gt_path;
  std::string name = "detector";
  bool json = false;
  double iou_threshold = 0.5;
  double max_occlusion = 1.0;
  EvalOptions eo;
  auto * det_opt = eval->add_option("--detections", det_path, "detections JSON file (with --ground-truth)")
    ->check(CLI::ExistingFile);
  auto * gt_opt = eval->add_option("--ground-truth", gt_path, "ground-truth JSON file (with --detections)")
    ->check(CLI::ExistingFile);
  auto * ds_opt = eval->add_option("--dataset", eo.dataset,
    "scene dataset folder: k-fold cross-validation over scenes (every detector trained per fold), or with "
    "--models scoring of already-trained models");
  det_opt->needs(gt_opt);
  gt_opt->needs(det_opt);
  det_opt->excludes(ds_opt);
  eval->add_option("--models", eo.models, "model directory (manifest.yaml) to score on --dataset without training")
    ->needs(ds_opt);
  eval->add_option("--folds", eo.folds, "cross-validation folds (scene i is in fold i mod folds)")->capture_default_str();
  eval->add_option("--pr-out", eo.pr_out, "folder for precision-recall plots pr_CLASS.png (2-D vs 3-D)");
  eval->add_option("--save-detections", eo.save_detections,
    "folder for each detector's detections, detections_DETECTOR.json (DATASET_FORMAT.md; image_id = the "
    "dataset's image id), to inspect or to score again with --detections")->needs(ds_opt);
  eval->add_option("--classes", eo.classes, "comma-separated classes")->capture_default_str();
  eval->add_option("--seed", eo.seed, "training seed")->capture_default_str();
  eval->add_option("--skip-scenes", eo.skip_scenes, "drop the first N scenes (e.g. a fixed split: train with "
    "--max-scenes 100, evaluate with --skip-scenes 100)")->capture_default_str()->check(CLI::NonNegativeNumber);
  eval->add_option("--max-scenes", eo.max_scenes, "then use only the first N scenes (0 = all)")->capture_default_str();
  add_knobs(eval, eo.knobs);
  bool no_cascades = false;
  eval->add_flag("--no-cascades", no_cascades, "skip the Haar cascades (cross-validation only)");
  eval->add_option("--name", name, "detector name used as key in the JSON output")->capture_default_str();
  eval->add_option("--iou", iou_threshold, "IoU a match must exceed")->capture_default_str();
  eval->add_option("--max-occlusion", max_occlusion,
    "annotations with occlusion above this are ignored (neither missed nor matched)")->capture_default_str();
  eval->add_flag("--json", json, "print one JSON object {\"classes\": {CLASS: {NAME: {\"ap\", \"max_f1\"}}}}");

  auto * dataset = app.add_subcommand("dataset",
    "Generate simulated cluttered desk scenes: each scene is a generated office world, a desk scan "
    "pose, a simulated laser sweep processed by the real scanner code and fused (MRF depth, normals, "
    "planes) as the pipeline does; saves colour, scanner depth, MRF depth, normals, planes and labels "
    "(DATASET_FORMAT.md). Progress on stderr.");
  SimDatasetParams sp;
  std::string out;
  std::string definition;
  dataset->add_option("--out", out, "output folder (created)")->required();
  dataset->add_option("--definition", definition,
    "frozen dataset definition YAML (config/datasets/*.yaml); overrides --scenes/--seed/--frames/--world-offices")
    ->check(CLI::ExistingFile);
  dataset->add_option("--scenes", sp.scenes, "number of scenes")->capture_default_str()->check(CLI::PositiveNumber);
  dataset->add_option("--seed", sp.seed, "first scene seed (scene k uses seed + k)")->capture_default_str();
  dataset->add_option("--world-offices", sp.world_offices, "offices per generated world")->capture_default_str();
  dataset->add_option("--frames", sp.frames, "laser frames per sweep")->capture_default_str();
  dataset->add_option("--threads", sp.threads, "worker threads of renderer and scanner")->capture_default_str();

  auto * import = app.add_subcommand("import",
    "Check an external labelled RGB-D dataset in the JSON + PNG layout of DATASET_FORMAT.md (dataset.json, "
    "colour PNG, 16-bit depth PNG in mm, intrinsics, optional planes) and print a summary; errors name "
    "the file, entry and field");
  std::string import_dir;
  bool import_json = false;
  import->add_option("--dataset", import_dir, "dataset folder holding dataset.json")->required();
  import->add_flag("--json", import_json, "print one JSON object");

  auto * train = app.add_subcommand("train",
    "Train every detector (patch_2d, patch_3d, features_3d, combined) for each class on a scene dataset and "
    "write a model directory (manifest.yaml + one YAML per class and detector). With --figures-definition, "
    "also regenerates a small fixed scene set and records the models' figures on it in the manifest.");
  TrainOptions to;
  train->add_option("--dataset", to.dataset, "scene dataset folder")->required();
  train->add_option("--out", to.out, "model directory to write")->required();
  train->add_option("--classes", to.classes, "comma-separated classes")->capture_default_str();
  train->add_option("--seed", to.seed, "training seed")->capture_default_str();
  train->add_option("--skip-scenes", to.skip_scenes, "drop the first N scenes")->capture_default_str()
    ->check(CLI::NonNegativeNumber);
  train->add_option("--max-scenes", to.max_scenes, "then train on the first N scenes only (0 = all)")
    ->capture_default_str();
  add_knobs(train, to.knobs);
  auto * fd = train->add_option("--figures-definition", to.figures_definition,
    "dataset definition whose generator settings make the manifest's figure scene set")->check(CLI::ExistingFile);
  train->add_option("--figures-seed", to.figures_seed, "first seed of the figure scene set")->needs(fd);
  train->add_option("--figures-scenes", to.figures_scenes, "scenes in the figure scene set")->needs(fd);

  CLI11_PARSE(app, argc, argv);

  try {
    if (*dataset) {
      return run_dataset(definition, sp, out, command_line(argc, argv));
    }
    if (*import) {
      return run_import(import_dir, import_json);
    }
    if (*train) {
      return run_train(to, command_line(argc, argv));
    }
    if (*eval && !eo.dataset.empty()) {
      eo.json = json;
      eo.cascades = !no_cascades;
      return run_eval_dataset(eo);
    }
    if (*eval && det_path.empty()) {
      std::cerr << "mantis-detect eval: give --detections and --ground-truth, or --dataset\n";
      return 2;
    }
    if (*eval) {
      const auto gt = load_ground_truth(gt_path, max_occlusion);
      const auto dets = load_detections(det_path);
      EvaluationParams p;
      p.iou_threshold = iou_threshold;
      const auto results = evaluate(dets, gt.annotations, p);
      if (json) {
        std::cout << evaluation_to_json(results, name) << "\n";
      } else {
        std::printf("%-16s %8s %8s %8s %8s %8s\n", "class", "AP", "max F1", "GT", "dets", "TP");
        for (const auto & [cls, r] : results) {
          std::printf("%-16s %8.3f %8.3f %8d %8d %8d\n", cls.c_str(), r.average_precision, r.max_f1,
            r.num_ground_truth, r.num_detections, r.true_positives);
        }
      }
    }
  } catch (const std::invalid_argument & e) {
    std::cerr << "mantis-detect: " << e.what() << "\n";
    return 2;
  } catch (const std::runtime_error & e) {
    std::cerr << "mantis-detect: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
