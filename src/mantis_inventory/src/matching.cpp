// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_inventory/matching.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace mantis_inventory
{

const char * to_string(Outcome o)
{
  switch (o) {
    case Outcome::kHit: return "hit";
    case Outcome::kDuplicate: return "duplicate";
    case Outcome::kFalsePositive: return "false_positive";
    case Outcome::kIgnored: return "ignored";
  }
  return "unknown";
}

void MatchParams::validate() const
{
  if (!(iou_threshold >= 0.0 && iou_threshold < 1.0)) {
    throw std::invalid_argument("MatchParams: iou_threshold must be in [0, 1), got " +
            std::to_string(iou_threshold));
  }
}

ScanMatch match_scan(const std::vector<DetectedObject> & detections,
  const std::vector<TruthObject> & truth, const MatchParams & params)
{
  params.validate();
  ScanMatch m;
  m.detections.resize(detections.size());
  m.truth_found_by.assign(truth.size(), -1);
  std::vector<size_t> order(detections.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return detections[a].probability > detections[b].probability;
    });
  for (const size_t d : order) {
    // Best overlapping object of the class, preferring one not found yet (PASCAL: the best
    // overlap decides; a found best overlap makes the detection a duplicate).
    int best = -1;
    double best_iou = params.iou_threshold;
    for (size_t t = 0; t < truth.size(); ++t) {
      if (truth[t].class_name != detections[d].class_name) {continue;}
      const double o = iou(detections[d].box, truth[t].box);
      if (o > best_iou) {
        best_iou = o;
        best = static_cast<int>(t);
      }
    }
    DetectionOutcome & out = m.detections[d];
    if (best < 0) {
      out.outcome = Outcome::kFalsePositive;
      continue;
    }
    out.truth = best;
    out.iou = best_iou;
    if (!truth[static_cast<size_t>(best)].counted) {
      out.outcome = Outcome::kIgnored;
    } else if (m.truth_found_by[static_cast<size_t>(best)] >= 0) {
      out.outcome = Outcome::kDuplicate;
    } else {
      out.outcome = Outcome::kHit;
      m.truth_found_by[static_cast<size_t>(best)] = static_cast<int>(d);
    }
  }
  return m;
}

std::vector<ClassRow> survey_table(const std::vector<ScoredScan> & scans,
  const std::vector<std::string> & classes)
{
  std::vector<ClassRow> rows;
  for (const std::string & c : classes) {
    ClassRow r;
    r.class_name = c;
    for (const ScoredScan & s : scans) {
      if (!s.detections || !s.truth || !s.match) {
        throw std::invalid_argument("survey_table: a ScoredScan has a null member");
      }
      if (s.match->detections.size() != s.detections->size() ||
        s.match->truth_found_by.size() != s.truth->size())
      {
        throw std::invalid_argument("survey_table: a match does not fit its scan's detections / truth");
      }
      for (size_t t = 0; t < s.truth->size(); ++t) {
        if ((*s.truth)[t].class_name == c && (*s.truth)[t].counted) {++r.count;}
      }
      for (size_t d = 0; d < s.detections->size(); ++d) {
        if ((*s.detections)[d].class_name != c) {continue;}
        const Outcome o = s.match->detections[d].outcome;
        if (o == Outcome::kHit) {++r.hit;}
        if (o == Outcome::kFalsePositive || o == Outcome::kDuplicate) {++r.error;}
      }
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.recall = r.count > 0 ? static_cast<double>(r.hit) / r.count : nan;
    r.precision = r.hit + r.error > 0 ? static_cast<double>(r.hit) / (r.hit + r.error) : nan;
    rows.push_back(r);
  }
  return rows;
}

std::string format_table(const std::string & title, const std::vector<ClassRow> & rows)
{
  const auto ratio = [](double v) {
      char b[16];
      if (std::isnan(v)) {return std::string("-");}
      std::snprintf(b, sizeof(b), "%.2f", v);
      return std::string(b);
    };
  size_t width = title.size();
  for (const auto & r : rows) {width = std::max(width, r.class_name.size());}
  char line[256];
  std::string out;
  std::snprintf(line, sizeof(line), "%-*s  %5s  %4s  %5s  %6s  %9s\n", static_cast<int>(width),
    title.c_str(), "COUNT", "HIT", "ERROR", "RECALL", "PRECISION");
  out += line;
  for (const auto & r : rows) {
    std::snprintf(line, sizeof(line), "%-*s  %5d  %4d  %5d  %6s  %9s\n", static_cast<int>(width),
      r.class_name.c_str(), r.count, r.hit, r.error, ratio(r.recall).c_str(), ratio(r.precision).c_str());
    out += line;
  }
  return out;
}

}  // namespace mantis_inventory
