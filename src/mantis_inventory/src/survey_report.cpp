// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_inventory/survey_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

namespace mantis_inventory
{
namespace
{

std::string quote(const std::string & s)
{
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof(b), "\\u%04x", c);
          out += b;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string num(double v)
{
  if (!std::isfinite(v)) {return "null";}
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string array(std::initializer_list<double> values)
{
  std::string out(1, '[');
  for (const double v : values) {
    if (out.size() > 1) {out += ", ";}
    out += num(v);
  }
  out += ']';
  return out;
}

std::string box(const Box & b) {return array({b.x, b.y, b.w, b.h});}
std::string vec3(const Eigen::Vector3d & p) {return array({p.x(), p.y(), p.z()});}

std::string rows_json(const std::vector<ClassRow> & rows)
{
  std::string out = "[";
  for (size_t i = 0; i < rows.size(); ++i) {
    const ClassRow & r = rows[i];
    out += (i ? ", " : "") + std::string("{\"class\": ") + quote(r.class_name) + ", \"count\": " +
      std::to_string(r.count) + ", \"hit\": " + std::to_string(r.hit) + ", \"error\": " +
      std::to_string(r.error) + ", \"recall\": " + num(r.recall) + ", \"precision\": " +
      num(r.precision) + "}";
  }
  return out + "]";
}

std::string timing_json(const ScanTiming & t)
{
  return "{\"sweep_s\": " + num(t.sweep_s) + ", \"scanner_s\": " + num(t.scanner_s) +
         ", \"fusion_s\": " + num(t.fusion_s) + ", \"detection_s\": " + num(t.detection_s) +
         ", \"perception_s\": " + num(t.perception_s) + ", \"scan_total_s\": " +
         num(t.scan_total_s) + "}";
}

std::string detections_json(const std::vector<DetectedObject> & ds, const ScanMatch & m,
  const std::vector<TruthObject> & truth)
{
  std::string out = "[";
  for (size_t i = 0; i < ds.size(); ++i) {
    const DetectedObject & d = ds[i];
    const DetectionOutcome o = i < m.detections.size() ? m.detections[i] : DetectionOutcome{};
    const std::string matched = o.truth >= 0 && static_cast<size_t>(o.truth) < truth.size() ?
      quote(truth[static_cast<size_t>(o.truth)].object_id) : "null";
    out += (i ? ", " : "") + std::string("{\"class\": ") + quote(d.class_name) + ", \"probability\": " +
      num(d.probability) + ", \"bbox\": " + box(d.box) + ", \"outcome\": " + quote(to_string(o.outcome)) +
      ", \"truth\": " + matched + ", \"map\": " + (d.has_position ? vec3(d.p_map) : "null") + "}";
  }
  return out + "]";
}

std::vector<ClassRow> table_of(const SurveyReport & report, bool baseline)
{
  std::vector<ScoredScan> scored;
  for (const ScanRecord & s : report.scans) {
    if (!s.ok) {continue;}
    scored.push_back(baseline ? ScoredScan{&s.baseline, &s.truth, &s.baseline_match} :
      ScoredScan{&s.detections, &s.truth, &s.match});
  }
  return survey_table(scored, report.classes);
}

}  // namespace

std::vector<ClassRow> detector_table(const SurveyReport & report) {return table_of(report, false);}
std::vector<ClassRow> baseline_table(const SurveyReport & report) {return table_of(report, true);}

TimingSummary timing_summary(const SurveyReport & report)
{
  TimingSummary s;
  const auto fields = [](ScanTiming & t) {
      return std::array<double *, 6>{&t.sweep_s, &t.scanner_s, &t.fusion_s, &t.detection_s,
        &t.perception_s, &t.scan_total_s};
    };
  for (const ScanRecord & r : report.scans) {
    if (!r.ok) {continue;}
    ScanTiming t = r.timing;
    const auto src = fields(t);
    const auto mean = fields(s.mean);
    const auto max = fields(s.max);
    for (size_t i = 0; i < src.size(); ++i) {
      *mean[i] += *src[i];
      *max[i] = std::max(*max[i], *src[i]);
    }
    ++s.scans;
  }
  if (s.scans > 0) {
    for (double * m : fields(s.mean)) {*m /= s.scans;}
  }
  return s;
}

std::string report_json(const SurveyReport & r)
{
  std::ostringstream o;
  o << "{\"world\": " << quote(r.world) << ", \"office\": " << quote(r.office)
    << ", \"detector\": " << quote(r.detector) << ", \"baseline_detector\": " << quote(r.baseline_detector)
    << ", \"classes\": [";
  for (size_t i = 0; i < r.classes.size(); ++i) {o << (i ? ", " : "") << quote(r.classes[i]);}
  o << "],\n \"tables\": {\"detector\": " << rows_json(detector_table(r));
  o << ", \"baseline\": " << (r.baseline_detector.empty() ? "[]" : rows_json(baseline_table(r))) << "},\n";
  const TimingSummary ts = timing_summary(r);
  o << " \"timing\": {\"scans\": " << ts.scans << ", \"mean_s\": " << timing_json(ts.mean)
    << ", \"max_s\": " << timing_json(ts.max) << "},\n";
  o << " \"peak_rss_mb\": " << num(r.peak_rss_mb) << ", \"survey_wall_s\": " << num(r.survey_wall_s)
    << ", \"map_file\": " << quote(r.map_file) << ",\n \"scans\": [";
  for (size_t i = 0; i < r.scans.size(); ++i) {
    const ScanRecord & s = r.scans[i];
    o << (i ? ",\n  " : "\n  ") << "{\"index\": " << s.index << ", \"desk\": " << quote(s.desk)
      << ", \"pose\": " << s.pose << ", \"stamp_ns\": " << s.stamp_ns << ", \"ok\": "
      << (s.ok ? "true" : "false") << ", \"error\": " << quote(s.error) << ", \"base\": ["
      << num(s.base_x) << ", " << num(s.base_y) << ", " << num(s.base_yaw) << "], \"camera\": {\"x\": "
      << num(s.camera.x) << ", \"y\": " << num(s.camera.y) << ", \"yaw\": " << num(s.camera.yaw)
      << ", \"hfov\": " << num(s.camera.hfov) << ", \"range\": " << num(s.camera.range)
      << "}, \"timing\": " << timing_json(s.timing) << ", \"image_file\": " << quote(s.image_file)
      << ",\n   \"truth\": [";
    for (size_t t = 0; t < s.truth.size(); ++t) {
      const TruthObject & g = s.truth[t];
      o << (t ? ", " : "") << "{\"id\": " << quote(g.object_id) << ", \"class\": " << quote(g.class_name)
        << ", \"bbox\": " << box(g.box) << ", \"visible\": " << num(g.visible_fraction)
        << ", \"counted\": " << (g.counted ? "true" : "false") << ", \"map\": " << vec3(g.p_map) << "}";
    }
    o << "],\n   \"detections\": " << detections_json(s.detections, s.match, s.truth)
      << ",\n   \"baseline\": " << detections_json(s.baseline, s.baseline_match, s.truth) << "}";
  }
  o << "]}\n";
  return o.str();
}

void write_report(const SurveyReport & report, const std::string & path)
{
  std::ofstream f(path);
  if (!f) {throw std::runtime_error("write_report: cannot open '" + path + "' for writing");}
  f << report_json(report);
  if (!f) {throw std::runtime_error("write_report: writing '" + path + "' failed");}
}

}  // namespace mantis_inventory
