// mantis_scanner::ScannerDriver — the laser-line scanner driver as a component.
//
// Ports
//   subscribes (device "sim")
//     /scanner/stripe_frames  mantis_msgs/msg/StripeFrame  keep_last 64, reliable. An ambient frame
//                             (laser_on = false) starts a sweep; laser frames are processed as they
//                             arrive (streaming SweepProcessor); frame_index == frame_count - 1 ends it.
//   publishes (stamp = the sweep's first frame, frame camera_optical_frame; std::unique_ptr,
//   zero-copy to in-process subscribers)
//     /camera/camera_info     sensor_msgs/msg/CameraInfo   keep_last 2, reliable: from camera_info_file
//     /camera/image_raw       sensor_msgs/msg/Image        keep_last 2, reliable: the ambient image (rgb8 /
//                             as received; bgr8 or mono8 from a recorded folder)
//                             device "sim": both at the START of the sweep (when its ambient frame
//                             arrives; camera_info first), so that image-only work downstream (the
//                             2-D detector) overlaps the sweep; device "recorded": after the depth
//                             and cloud
//     /scanner/depth          sensor_msgs/msg/Image        keep_last 2, reliable: 32FC1, metres, NaN = none
//     /scanner/points         sensor_msgs/msg/PointCloud2  keep_last 2, reliable: organised (camera raster),
//                             fields x y z intensity float32, NaN where no return
//                             (both after the last frame of the sweep)
//   clients
//     sweep_service (default /sim_world/sweep)  mantis_msgs/srv/Scan  (device "sim")
//   services
//     ~/scan                  mantis_msgs/srv/Scan
//                             "sim": forwards the request to sweep_service (asynchronously, so one
//                             single-threaded executor can run simulator and driver) and replies at
//                             once: success = the sweep service was available, sweep_id = 0,
//                             points = 0; the result follows on /scanner/depth and /scanner/points,
//                             a refusal by the simulator is logged. "recorded": reads the folder,
//                             processes it and replies with sweep_id, points and processing_time.
//   parameters
//     camera_info_file   string  share/mantis_scanner/config/sim_camera.yaml  camera_info YAML
//     laser_file         string  share/mantis_scanner/config/sim_laser.yaml   laser/stage YAML
//     device             string  "sim"      "sim" | "recorded"
//     recorded_folder    string  ""         folder of RecordedFramesDevice (device "recorded")
//     recorded_degrees_per_number double 1.0  (frames named by number, without frames.csv) [deg]
//     sweep_service      string  "/sim_world/sweep"
//     min_contrast       double  20         stripe peak contrast threshold [grey levels]
//     max_width_px       double  20         widest accepted stripe [px]
//     gap_threshold_m    double  0.02       no interpolation across larger depth steps [m]
//     roi_half_width_px  int     24         stripe search window around the previous stripe [px]
//     threads            int     2          worker threads per frame
// A missing or malformed calibration file makes the constructor throw
// mantis_scanner::CalibrationFileError naming the file and the field.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mantis_runtime/node.hpp"
#include "mantis_runtime/node_options.hpp"

namespace mantis_scanner
{

class ScannerDriver : public mantis::Node
{
public:
  struct Params
  {
    std::string camera_info_file;
    std::string laser_file;
    std::string device = "sim";
    std::string recorded_folder;
    double recorded_degrees_per_number = 1.0;
    std::string sweep_service = "/sim_world/sweep";
    double min_contrast = 20.0;
    double max_width_px = 20.0;
    double gap_threshold_m = 0.02;
    int64_t roi_half_width_px = 24;
    int64_t threads = 2;
  };

  explicit ScannerDriver(const mantis::NodeOptions & options);
  ~ScannerDriver() override;

  /// Test hook: addresses of the StripeFrame objects received in the current / last sweep.
  std::vector<const void *> received_frame_addresses() const;
  /// Measured times of the last sweep [s]: sum of per-frame processing, and last frame -> published.
  double last_processing_s() const;
  double last_publish_latency_s() const;

private:
  struct State;
  static Params declare_params(mantis::Node & node);
  Params params_;
  std::unique_ptr<State> state_;
};

}  // namespace mantis_scanner
