// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INVENTORY__SURVEY_REPORT_HPP_
#define MANTIS_INVENTORY__SURVEY_REPORT_HPP_

/// @file
/// The record of a desk survey (what each scan saw, found and cost) and its JSON report.
///
/// report.json layout (one object):
///   {"world": ..., "office": ..., "detector": ..., "baseline_detector": ..., "classes": [...],
///    "tables": {"detector": [ROW...], "baseline": [ROW...]},      ROW = {"class", "count", "hit",
///                                                                  "error", "recall", "precision"}
///    "timing": {"scans", "mean_s": {STAGES}, "max_s": {STAGES}},  STAGES = sweep_s, scanner_s,
///                                                                  fusion_s, detection_s,
///                                                                  perception_s, scan_total_s
///    "peak_rss_mb", "survey_wall_s", "map_file",
///    "scans": [{"index", "desk", "pose", "stamp_ns", "ok", "error", "base": [x, y, yaw],
///               "camera": {"x", "y", "yaw", "hfov", "range"}, "timing": {STAGES},
///               "image_file", "truth": [{"id", "class", "bbox": [x, y, w, h], "visible",
///               "counted", "map": [x, y, z]}], "detections": [DET...], "baseline": [DET...]}]}
///   DET = {"class", "probability", "bbox", "outcome" (hit | duplicate | false_positive |
///          ignored), "truth" (matched object id or null), "map": [x, y, z] or null}
/// Non-finite numbers (e.g. the recall of a class with no ground truth) are written as null.

#include <cstdint>
#include <string>
#include <vector>

#include "mantis_inventory/matching.hpp"

namespace mantis_inventory
{

/// Where the camera looked from, on the floor plan (for the map figure).
struct CameraView
{
  double x = 0.0;       ///< camera position in the map [m]
  double y = 0.0;
  double yaw = 0.0;     ///< heading of the optical axis projected onto the floor [rad]
  double hfov = 1.0;    ///< horizontal field of view [rad]
  double range = 1.5;   ///< drawn wedge length [m]
};

/// Wall-clock stage times of one scan [s] (see DeskSurvey for how each is observed).
struct ScanTiming
{
  double sweep_s = 0.0;       ///< scan request -> last stripe frame published
  double scanner_s = 0.0;     ///< last stripe frame -> /scanner/depth
  double fusion_s = 0.0;      ///< /scanner/depth -> /fusion/planes
  double detection_s = 0.0;   ///< /fusion/planes -> /detections
  double perception_s = 0.0;  ///< last stripe frame -> /detections (target <= 0.5 s)
  double scan_total_s = 0.0;  ///< teleport request -> every result of the scan received
};

struct ScanRecord
{
  int index = 0;
  std::string desk;
  int pose = 0;
  int64_t stamp_ns = 0;
  bool ok = false;            ///< every result arrived; false: `error` says what was missing
  std::string error;
  double base_x = 0.0, base_y = 0.0, base_yaw = 0.0;  ///< base pose in the map (TF)
  CameraView camera;
  ScanTiming timing;
  std::string image_file;     ///< annotated image, relative to the output folder
  std::vector<TruthObject> truth;
  std::vector<DetectedObject> detections;  ///< the main (3-D) detector
  std::vector<DetectedObject> baseline;    ///< the 2-D baseline on the same scene
  ScanMatch match;
  ScanMatch baseline_match;
};

struct SurveyReport
{
  std::string world;
  std::string office;
  std::string detector;
  std::string baseline_detector;  ///< "" when none ran
  std::vector<std::string> classes;
  std::vector<ScanRecord> scans;
  double peak_rss_mb = 0.0;
  double survey_wall_s = 0.0;
  std::string map_file;
};

/// Tables of the main detector and of the baseline over the scans that are ok.
std::vector<ClassRow> detector_table(const SurveyReport & report);
std::vector<ClassRow> baseline_table(const SurveyReport & report);

/// Mean and maximum of each stage over the scans that are ok.
struct TimingSummary
{
  int scans = 0;
  ScanTiming mean;
  ScanTiming max;
};
TimingSummary timing_summary(const SurveyReport & report);

/// The report as JSON text (layout in the file comment).
std::string report_json(const SurveyReport & report);
/// Writes report_json to `path`; throws std::runtime_error naming the file on failure.
void write_report(const SurveyReport & report, const std::string & path);

}  // namespace mantis_inventory

#endif  // MANTIS_INVENTORY__SURVEY_REPORT_HPP_
