// mantis-detect: detection tools. `eval` scores detections against ground truth (PASCAL VOC 2007
// rules: IoU > 0.5, 11-point AP, maximum F1).
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "mantis_detection/dataset_io.hpp"
#include "mantis_detection/evaluation.hpp"

int main(int argc, char ** argv)
{
  using namespace mantis::detection;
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
  eval->add_option("--detections", det_path, "detections JSON file")->required()->check(CLI::ExistingFile);
  eval->add_option("--ground-truth", gt_path, "ground-truth JSON file")->required()->check(CLI::ExistingFile);
  eval->add_option("--name", name, "detector name used as key in the JSON output")->capture_default_str();
  eval->add_option("--iou", iou_threshold, "IoU a match must exceed")->capture_default_str();
  eval->add_option("--max-occlusion", max_occlusion,
    "annotations with occlusion above this are ignored (neither missed nor matched)")->capture_default_str();
  eval->add_flag("--json", json, "print one JSON object {\"classes\": {CLASS: {NAME: {\"ap\", \"max_f1\"}}}}");

  CLI11_PARSE(app, argc, argv);

  try {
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
  }
  return 0;
}
