// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INVENTORY__COMPONENTS__DESK_SURVEY_HPP_
#define MANTIS_INVENTORY__COMPONENTS__DESK_SURVEY_HPP_

/// @file
/// mantis_inventory::DeskSurvey — drives the desk survey of one office and writes its report.
///
/// For each desk of the office (desks and scan poses from the world file's annotations, scan
/// poses in file order, `poses_per_desk` of them) it sets the simulator's teleport_desk /
/// teleport_pose parameters (parameter service), calls the simulator's ~/teleport, waits
/// `settle_s`, calls the scanner's scan service and collects, by the stamp of that sweep, the
/// simulator's ground truth, the camera image, the detections of the main detector (2-D and 3-D)
/// and of the baseline. Each detection's 3-D centre is transformed into `map` through TF at the
/// scan's stamp. A scan whose results do not all arrive within `scan_timeout_s` is retried
/// (`scan_retries` times), then recorded as failed; when the publisher of /detections goes away
/// and comes back during a scan (detector unloaded and loaded again) the scan is retried at once.
/// When every scan is done it writes into `output_dir`: report.json (survey_report.hpp),
/// scans/scan_NN_DESK_pP.png (annotated, main detector left, baseline right) and map.png
/// (figures.hpp), prints the tables of the main detector and of the baseline, publishes
/// /desk_survey/done and, with shutdown_when_done, shuts the process's context down (the
/// container then exits with status 0).
///
/// Timing of a scan, from the publication times of the stages' outputs (MessageInfo
/// source_timestamp_ns, system clock; independent of when this node's callbacks run):
///   sweep_s      scan request -> /scanner/sweep_info (published after the last stripe frame)
///   scanner_s    /scanner/sweep_info -> /scanner/depth
///   fusion_s     /scanner/depth -> /fusion/planes
///   detection_s  /fusion/planes -> /detections
///   perception_s /scanner/sweep_info -> /detections (the after-the-last-frame latency)
///   scan_total_s teleport request -> all results in
/// The report also gives the process's peak resident memory (getrusage, the whole container).
///
/// Subscribes (reliable, keep_last 10):
///   /sim/ground_truth     vision_msgs/msg/Detection2DArray   EVALUATION ONLY (scoring)
///   /scanner/sweep_info   mantis_msgs/msg/SweepInfo          end of a sweep (timing)
///   /scanner/depth        sensor_msgs/msg/Image              (timing only)
///   /fusion/planes        mantis_msgs/msg/PlaneArray         (timing only)
///   /camera/image_raw     sensor_msgs/msg/Image              the scan's image (annotated output)
///   /camera/camera_info   sensor_msgs/msg/CameraInfo         field of view for the map
///   /detections, /detections_3d, /detections_baseline   vision_msgs (see DetectorNode)
///   /tf, /tf_static       (TransformListener)
/// Publishes:
///   /inventory/objects    mantis_msgs/msg/ObjectRecord  keep_last 100, reliable: per detection of
///                         the main detector with depth, its map position and extent, room, desk
///                         and scan index (header: the scan's stamp, frame map)
///   /desk_survey/done     std_msgs/msg/String  keep_last 1, reliable, transient_local: the
///                         report path (or "failed: why"), once, when the survey is finished
/// Clients:
///   <sim_node>/set_parameters  rcl_interfaces/srv/SetParameters
///   <sim_node>/teleport        std_srvs/srv/Trigger
///   <scan_service>             mantis_msgs/srv/Scan
/// Parameters:
///   world              string    ""        world YAML (desks, rooms, map); "" = the installed
///                                          share/mantis_sim/worlds/office4.yaml
///   office             string    ""        room id; "" = the office of the first annotated desk;
///                                          "all" = every desk of the world
///   poses_per_desk     int       1         scan poses per desk (0 = all annotated)
///   output_dir         string    "output/desk_survey"
///   shutdown_when_done bool      true
///   sim_node           string    "/sim_world"
///   scan_service       string    "/scanner_driver/scan"
///   detector_label     string    "combined"  name of the detector on /detections (report)
///   baseline_label     string    "patch_2d"  name of the one on /detections_baseline; "" = no
///                                            baseline (not waited for)
///   classes            string[]  [mug, cup, stapler]  classes scored (other ground truth dropped)
///   class_aliases      string[]  ["paper_cup=cup"]    simulator class -> detector class
///   min_box_side       int       12        ground truth smaller (either side, px) is not counted
///   max_occlusion      double    0.6       ground truth more occluded is not counted
///   iou_threshold      double    0.5
///   settle_s           double    0.3       wait after a teleport [s, wall]
///   scan_timeout_s     double    180       [s, wall]
///   scan_retries       int       1
///   start_delay_s      double    1.0       wait before the first scan (components loading) [s]
///   start_timeout_s    double    120       give up (report with no scans, then as when done) when
///                                          the services and publishers are not all up by then [s]
///   map_pixels_per_metre double  60

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "mantis_inventory/survey_report.hpp"
#include "mantis_runtime/node.hpp"
#include "mantis_runtime/node_options.hpp"

namespace mantis_inventory
{

class DeskSurvey : public mantis::Node
{
public:
  struct Params
  {
    std::string world;
    std::string office;
    int64_t poses_per_desk = 1;
    std::string output_dir = "output/desk_survey";
    bool shutdown_when_done = true;
    std::string sim_node = "/sim_world";
    std::string scan_service = "/scanner_driver/scan";
    std::string detector_label = "combined";
    std::string baseline_label = "patch_2d";
    std::vector<std::string> classes{"mug", "cup", "stapler"};
    std::vector<std::string> class_aliases{"paper_cup=cup"};
    int64_t min_box_side = 12;
    double max_occlusion = 0.6;
    double iou_threshold = 0.5;
    double settle_s = 0.3;
    double scan_timeout_s = 180.0;
    int64_t scan_retries = 1;
    double start_delay_s = 1.0;
    double start_timeout_s = 120.0;
    double map_pixels_per_metre = 60.0;
  };

  explicit DeskSurvey(const mantis::NodeOptions & options);
  ~DeskSurvey() override;

  bool done() const;
  /// The report so far (complete once done()).
  const SurveyReport & report() const;

private:
  struct State;
  Params declare_params();
  void tick();
  void fail_attempt(const std::string & why);
  void next_scan();
  void record_scan();
  void finish();
  Params params_;
  std::unique_ptr<State> state_;
};

}  // namespace mantis_inventory

#endif  // MANTIS_INVENTORY__COMPONENTS__DESK_SURVEY_HPP_
