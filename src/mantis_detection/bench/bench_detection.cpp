// mantis-bench-detection: trains a small 3-D patch detector on synthetic scenes, then times
// detection on one synthetic 640x480 scene. Training time is reported separately.
// With --models DIR --dataset DIR [--scene K] [--detector NAME ...]: times every (or the named)
// detector of a trained model set (all its classes) on one scene of a scene dataset: wall-clock
// median and minimum, and the process CPU time per run (all threads; robust on a shared machine).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <cstdio>
#include <iostream>
#include <vector>

#include <CLI/CLI.hpp>

#include "mantis_detection/evaluation.hpp"
#include "mantis_detection/model_set.hpp"
#include "mantis_detection/patch_detector.hpp"
#include "mantis_detection/scene_dataset.hpp"
#include "mantis_detection/synthetic.hpp"

int main(int argc, char ** argv)
{
  using namespace mantis::detection;
  using Clock = std::chrono::steady_clock;
  CLI::App app{"Benchmark of the patch detector: trains on synthetic 160x120 scenes (seeded), then "
    "detects mugs in a synthetic 640x480 scene; prints ms per image"};
  bool json = false;
  int repeats = 5;
  int train_scenes = 20;
  bool vision_only = false;
  app.add_flag("--json", json, "print exactly one JSON object on stdout");
  app.add_option("--repeats", repeats, "timed detection runs")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--train-scenes", train_scenes, "synthetic training scenes")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_flag("--vision-only", vision_only, "benchmark the 2-D variant (no depth, no pruning)");
  std::string models_dir;
  std::string dataset_dir;
  int scene_index = 0;
  auto * mo = app.add_option("--models", models_dir,
    "model directory (manifest.yaml): time every detector of every class on one dataset scene instead")
    ->check(CLI::ExistingDirectory);
  auto * dso = app.add_option("--dataset", dataset_dir, "scene dataset folder (with --models)")->needs(mo);
  mo->needs(dso);
  app.add_option("--scene", scene_index, "index of the dataset scene (with --models)")->capture_default_str();
  std::vector<std::string> only;
  app.add_option("--detector", only, "time only these detectors (with --models; repeatable; default all)");
  CLI11_PARSE(app, argc, argv);

  if (!models_dir.empty()) {
    try {
      const ModelSet models = ModelSet::load(models_dir);
      LoadOptions lo;
      lo.scanner_depth = models.needs_scanner_depth();
      SceneDataset ds = load_scene_dataset(dataset_dir, lo);
      if (scene_index < 0 || scene_index >= static_cast<int>(ds.scenes.size())) {
        std::cerr << "mantis-bench-detection: --scene " << scene_index << " outside 0.." << ds.scenes.size() - 1 << "\n";
        return 2;
      }
      const SceneRecord & sc = ds.scenes[static_cast<std::size_t>(scene_index)];
      const SceneInput in = sc.input();
      std::vector<GroundTruth> gt;
      for (const auto & l : sc.labels) {
        gt.push_back(GroundTruth{0, l.class_name, l.box, l.difficult});
      }
      std::string rows;
      if (!json) {
        std::printf("scene %d of %s (%dx%d), classes:", scene_index, dataset_dir.c_str(), sc.image.cols, sc.image.rows);
        for (const auto & c : models.classes()) {
          std::printf(" %s", c.c_str());
        }
        std::printf("\n%-12s %12s %12s %12s %10s\n", "detector", "median ms", "min ms", "cpu ms", "detections");
      }
      for (const auto & det : ModelSet::detector_names()) {
        if (!models.has(det) || (!only.empty() && std::find(only.begin(), only.end(), det) == only.end())) {
          continue;
        }
        std::vector<double> t;
        std::vector<double> cpu;
        std::size_t n = 0;
        for (int r = 0; r < repeats; ++r) {
          const std::clock_t c0 = std::clock();
          const auto a = Clock::now();
          n = models.detect(in, det).size();
          t.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
          cpu.push_back(1000.0 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
        }
        std::sort(t.begin(), t.end());
        std::sort(cpu.begin(), cpu.end());
        if (json) {
          char buf[256];
          std::snprintf(buf, sizeof(buf), "%s\"%s\": {\"median_ms\": %.2f, \"min_ms\": %.2f, "
            "\"cpu_ms_median\": %.2f, \"detections\": %zu}",
            rows.empty() ? "" : ", ", det.c_str(), t[t.size() / 2], t.front(), cpu[cpu.size() / 2], n);
          rows += buf;
        } else {
          std::printf("%-12s %12.2f %12.2f %12.2f %10zu\n", det.c_str(), t[t.size() / 2], t.front(),
            cpu[cpu.size() / 2], n);
        }
      }
      if (json) {
        std::printf("{\"mode\": \"models\", \"scene\": %d, \"image\": [%d, %d], \"classes\": %zu, "
          "\"repeats\": %d, \"detectors\": {%s}}\n", scene_index, sc.image.cols, sc.image.rows,
          models.classes().size(), repeats, rows.c_str());
      }
    } catch (const std::exception & e) {
      std::cerr << "mantis-bench-detection: " << e.what() << "\n";
      return 2;
    }
    return 0;
  }

  std::vector<TrainingImage> train;
  for (int i = 0; i < train_scenes; ++i) {
    SyntheticSceneParams sp;
    sp.seed = 1000 + static_cast<std::uint64_t>(i);
    const auto s = render_mug_scene(sp);
    train.push_back(TrainingImage{s.image, s.depth, s.fx, s.fy, s.mugs, {}, {}});
  }
  PatchDetectorParams p;
  p.use_depth = !vision_only;
  p.dictionary.num_patches = 60;
  p.boost.rounds = 60;
  p.seed = 3;
  std::cerr << "training on " << train_scenes << " scenes...\n";
  const auto t0 = Clock::now();
  TrainingReport report;
  const PatchDetector trained = PatchDetector::train(train, p, &report);
  const double train_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();

  // The 640x480 scene has four times the focal length: the same mugs are four times larger in
  // pixels, so the detector runs with pyramid scales 4x smaller (objects 96-128 px).
  PatchDetectorParams dp = trained.params();
  SyntheticSceneParams sp;
  sp.size = {640, 480};
  sp.fx = 640.0;
  sp.num_mugs = 3;
  sp.num_pictures = 3;
  sp.clutter = 12;
  sp.seed = 77;
  const auto scene = render_mug_scene(sp);
  const double factor = 0.25;
  std::cerr << "detecting (" << repeats << " runs)...\n";
  std::vector<double> times;
  std::vector<Detection> dets;
  DetectionStats stats;
  PatchDetectorParams scaled = dp;
  scaled.max_scale = dp.max_scale * factor;
  scaled.min_scale = dp.min_scale * factor;
  const PatchDetector det = PatchDetector::with_params(trained, scaled);
  for (int r = 0; r < repeats; ++r) {
    const auto a = Clock::now();
    dets = det.detect(scene.image, scene.depth, scene.fx, scene.fy, &stats);
    times.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
  }
  std::sort(times.begin(), times.end());
  const double median_ms = times[times.size() / 2];
  std::vector<GroundTruth> gt;
  for (const auto & b : scene.mugs) {
    gt.push_back(GroundTruth{0, "mug", b, false});
  }
  const auto ev = evaluate_class(dets, gt, "mug");
  const double mpix = 640.0 * 480.0 / 1e6;
  if (json) {
    std::printf("{\"variant\": \"%s\", \"image\": [640, 480], \"train_ms\": %.1f, \"train_scenes\": %d, "
      "\"patches\": %d, \"stumps\": %zu, \"detect_ms_median\": %.2f, \"detect_ms_min\": %.2f, "
      "\"megapixels_per_s\": %.3f, \"windows\": %lld, \"pruned\": %lld, \"scored\": %lld, "
      "\"scene_ap\": %.3f}\n",
      vision_only ? "2d" : "3d", train_ms, train_scenes, report.final_patches,
      det.classifier().stumps().size(), median_ms, times.front(), mpix / (median_ms / 1000.0),
      stats.windows, stats.pruned, stats.scored, ev.average_precision);
  } else {
    std::printf("variant              %s\n", vision_only ? "2-D (intensity+gradient)" : "3-D (intensity+gradient+depth, pruning)");
    std::printf("training             %.1f ms (%d scenes, %d positives, %d+%d negatives, %d patches, %zu stumps)\n",
      train_ms, train_scenes, report.positives, report.negatives, report.hard_negatives,
      report.final_patches, det.classifier().stumps().size());
    std::printf("detect 640x480       %.2f ms median, %.2f ms min over %d runs (%.2f Mpixel/s)\n",
      median_ms, times.front(), repeats, mpix / (median_ms / 1000.0));
    std::printf("windows              %lld (pruned %lld, scored %lld)\n", stats.windows, stats.pruned, stats.scored);
    std::printf("scene AP             %.3f (%zu mugs, %zu pictures)\n", ev.average_precision,
      scene.mugs.size(), scene.pictures.size());
  }
  return 0;
}
