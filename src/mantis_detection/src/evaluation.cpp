#include "mantis_detection/evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>
#include <stdexcept>

namespace mantis::detection
{

double iou(const Box & a, const Box & b)
{
  if (a.w <= 0.0 || a.h <= 0.0 || b.w <= 0.0 || b.h <= 0.0) {
    return 0.0;
  }
  const double ix = std::max(0.0, std::min(a.x + a.w, b.x + b.w) - std::max(a.x, b.x));
  const double iy = std::max(0.0, std::min(a.y + a.h, b.y + b.h) - std::max(a.y, b.y));
  const double inter = ix * iy;
  const double uni = a.w * a.h + b.w * b.h - inter;
  return uni > 0.0 ? inter / uni : 0.0;
}

void validate(const EvaluationParams & params)
{
  if (!(params.iou_threshold >= 0.0 && params.iou_threshold < 1.0)) {
    throw std::invalid_argument(
      "EvaluationParams.iou_threshold must be in [0, 1), got " +
      std::to_string(params.iou_threshold));
  }
}

ClassEvaluation evaluate_class(
  const std::vector<Detection> & detections, const std::vector<GroundTruth> & ground_truth,
  const std::string & class_name, const EvaluationParams & params)
{
  validate(params);
  ClassEvaluation out;
  out.class_name = class_name;

  std::vector<const GroundTruth *> gts;
  for (const auto & g : ground_truth) {
    if (g.class_name == class_name) {
      gts.push_back(&g);
      if (!g.difficult) {
        ++out.num_ground_truth;
      }
    }
  }
  std::vector<const Detection *> dets;
  for (const auto & d : detections) {
    if (d.class_name == class_name) {
      if (!std::isfinite(d.score)) {
        throw std::invalid_argument("detection of class '" + class_name + "' has a non-finite score");
      }
      dets.push_back(&d);
    }
  }
  // Stable sort keeps input order among equal scores, so results are deterministic.
  std::stable_sort(dets.begin(), dets.end(), [](const Detection * a, const Detection * b) {
    return a->score > b->score;
  });

  std::vector<bool> matched(gts.size(), false);
  // outcome: 1 = true positive, 0 = false positive, -1 = ignored (matched a difficult box)
  std::vector<int> outcome(dets.size(), 0);
  for (std::size_t i = 0; i < dets.size(); ++i) {
    double best = params.iou_threshold;
    int best_j = -1;
    bool best_unmatched = false;
    // Prefer the highest-IoU unmatched box; fall back to a matched one to flag a duplicate.
    for (std::size_t j = 0; j < gts.size(); ++j) {
      if (gts[j]->image_id != dets[i]->image_id) {
        continue;
      }
      const double o = iou(dets[i]->box, gts[j]->box);
      if (o <= params.iou_threshold) {
        continue;
      }
      const bool unmatched = !matched[j];
      if ((unmatched && !best_unmatched) || (unmatched == best_unmatched && o > best)) {
        best = o;
        best_j = static_cast<int>(j);
        best_unmatched = unmatched;
      }
    }
    if (best_j < 0) {
      outcome[i] = 0;
    } else if (gts[best_j]->difficult) {
      outcome[i] = -1;
    } else if (best_unmatched) {
      matched[best_j] = true;
      outcome[i] = 1;
    } else {
      outcome[i] = 0;  // duplicate of an already matched box
    }
  }

  int tp = 0;
  int fp = 0;
  for (std::size_t i = 0; i < dets.size(); ++i) {
    if (outcome[i] == 1) {
      ++tp;
    } else if (outcome[i] == 0) {
      ++fp;
    }
    const bool last_of_score = (i + 1 == dets.size()) || dets[i + 1]->score != dets[i]->score;
    if (!last_of_score || tp + fp == 0) {
      continue;
    }
    PrPoint p;
    p.threshold = dets[i]->score;
    p.precision = static_cast<double>(tp) / static_cast<double>(tp + fp);
    p.recall = out.num_ground_truth > 0 ?
      static_cast<double>(tp) / static_cast<double>(out.num_ground_truth) : 0.0;
    out.curve.push_back(p);
    if (p.precision + p.recall > 0.0) {
      const double f1 = 2.0 * p.precision * p.recall / (p.precision + p.recall);
      if (f1 > out.max_f1) {
        out.max_f1 = f1;
        out.max_f1_threshold = p.threshold;
      }
    }
  }
  out.true_positives = tp;
  out.num_detections = tp + fp;
  out.average_precision = out.num_ground_truth > 0 ? interpolated_ap_11(out.curve) : 0.0;
  return out;
}

std::map<std::string, ClassEvaluation> evaluate(
  const std::vector<Detection> & detections, const std::vector<GroundTruth> & ground_truth,
  const EvaluationParams & params)
{
  validate(params);
  std::set<std::string> classes;
  for (const auto & d : detections) {
    classes.insert(d.class_name);
  }
  for (const auto & g : ground_truth) {
    classes.insert(g.class_name);
  }
  std::map<std::string, ClassEvaluation> out;
  for (const auto & c : classes) {
    out.emplace(c, evaluate_class(detections, ground_truth, c, params));
  }
  return out;
}

double interpolated_ap_11(const std::vector<PrPoint> & curve)
{
  double sum = 0.0;
  for (int k = 0; k <= 10; ++k) {
    const double r = k / 10.0;
    double pmax = 0.0;
    for (const auto & p : curve) {
      // Small tolerance so that e.g. recall 0.3 (= 3/10 computed in floating point) counts for r=0.3.
      if (p.recall >= r - 1e-12) {
        pmax = std::max(pmax, p.precision);
      }
    }
    sum += pmax;
  }
  return sum / 11.0;
}

std::vector<std::size_t> non_maximum_suppression(
  const std::vector<Box> & boxes, const std::vector<double> & scores, double iou_threshold,
  std::size_t max_kept, const std::vector<int> & groups)
{
  if (boxes.size() != scores.size() || (!groups.empty() && groups.size() != boxes.size())) {
    throw std::invalid_argument(
      "non_maximum_suppression: boxes (" + std::to_string(boxes.size()) + "), scores (" +
      std::to_string(scores.size()) + ") and groups (" + std::to_string(groups.size()) +
      ", or none) differ in size");
  }
  std::vector<std::size_t> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return scores[a] > scores[b];
  });
  std::vector<std::size_t> kept;
  for (std::size_t i : order) {
    bool keep = true;
    for (std::size_t k : kept) {
      if ((groups.empty() || groups[i] != groups[k]) && iou(boxes[i], boxes[k]) > iou_threshold) {
        keep = false;
        break;
      }
    }
    if (keep) {
      kept.push_back(i);
      if (kept.size() >= max_kept) {
        break;
      }
    }
  }
  return kept;
}

std::vector<Box> vote_boxes(const std::vector<Box> & boxes, const std::vector<double> & scores,
  const std::vector<std::size_t> & kept, double min_iou, double scale)
{
  if (boxes.size() != scores.size()) {
    throw std::invalid_argument("vote_boxes: boxes (" + std::to_string(boxes.size()) + ") and scores (" +
      std::to_string(scores.size()) + ") differ in size");
  }
  if (!(min_iou >= 0.0 && min_iou <= 1.0) || !(scale > 0.0)) {
    throw std::invalid_argument("vote_boxes: need min_iou in [0, 1] and scale > 0");
  }
  std::vector<Box> out;
  out.reserve(kept.size());
  for (const std::size_t k : kept) {
    if (k >= boxes.size()) {
      throw std::invalid_argument("vote_boxes: kept index " + std::to_string(k) + " out of range (" +
        std::to_string(boxes.size()) + " boxes)");
    }
    double sw = 0.0;
    double x0 = 0.0;
    double y0 = 0.0;
    double x1 = 0.0;
    double y1 = 0.0;
    for (std::size_t j = 0; j < boxes.size(); ++j) {
      if (j != k && iou(boxes[j], boxes[k]) < min_iou) {
        continue;
      }
      const double w = std::exp((scores[j] - scores[k]) / scale);
      const Box & b = boxes[j];
      sw += w;
      x0 += w * b.x;
      y0 += w * b.y;
      x1 += w * (b.x + b.w);
      y1 += w * (b.y + b.h);
    }
    out.push_back(Box{x0 / sw, y0 / sw, (x1 - x0) / sw, (y1 - y0) / sw});
  }
  return out;
}

}  // namespace mantis::detection
