// mantis_sim::SimWorld — the simulated robot in an office world as a component.
//
// Ports
//   publishes
//     /clock                 rosgraph_msgs/msg/Clock         ClockQoS (best effort, keep_last 1)
//     /tf                    tf2_msgs/msg/TFMessage          keep_last 100, reliable   odom -> base_link, and
//                            map -> odom when publish_map_tf (the simulator as a perfect localiser:
//                            map -> base_link is the true pose, whatever the odometry's slip), and
//                            base_link -> each arm link of the URDF chain (forward kinematics)
//     /tf_static             tf2_msgs/msg/TFMessage          keep_last 1, reliable, transient_local
//                            base_link -> camera_link -> camera_optical_frame, base_link -> laser_stage
//                            (nominal laser origin), base_link -> laser_link (2-D LIDAR)
//     /odom                  nav_msgs/msg/Odometry           keep_last 10, reliable  (wheel odometry)
//     /scan                  sensor_msgs/msg/LaserScan       SensorDataQoS            frame laser_link
//     /joint_states          sensor_msgs/msg/JointState      keep_last 10  left/right wheel angles and the
//                            arm's six joints (position, velocity; names as in the URDF)
//     /sim/contacts          diagnostic_msgs/msg/DiagnosticArray keep_last 10, reliable: each step with
//                            contacts (and once, empty, when they end): per contact name = "base" or the
//                            arm link, hardware_id = obstacle id, message = wall | furniture | door,
//                            values x, y, z (map frame), depth [m]
//     /sim/door_states       diagnostic_msgs/msg/DiagnosticArray keep_last 10, reliable, 10 Hz and when a
//                            door moved. EVALUATION ONLY: per door name = id, message = locked | latched |
//                            unlatched, values open_angle, velocity, lever_angle, latched, locked, held
//     /camera/image_raw      sensor_msgs/msg/Image           SensorDataQoS (rgb8)  only when camera_rate_hz > 0
//     /camera/camera_info    sensor_msgs/msg/CameraInfo      SensorDataQoS         only when camera_rate_hz > 0
//     /scanner/stripe_frames mantis_msgs/msg/StripeFrame     keep_last 64, reliable: per sweep one ambient
//                            frame (laser_on = false) then frame_count laser frames, published with
//                            publish(std::unique_ptr) (in-process subscribers get the same object)
//     /scanner/sweep_info    mantis_msgs/msg/SweepInfo       keep_last 10, reliable: after the last frame
//     /sim/ground_truth      vision_msgs/msg/Detection2DArray keep_last 10, reliable. EVALUATION ONLY
//                            (perception must not subscribe): per sweep, when it starts, the visible
//                            object boxes of the sweep's ambient render. header = the sweep's first
//                            frame (stamp and camera_optical_frame, so it pairs with /scanner/depth
//                            and the detections of that scan); per object: bbox (pixels, centre and
//                            size of the visible pixels' box), id = object id, results[0]:
//                            hypothesis.class_id = simulator class name (mug, paper_cup, stapler, ...),
//                            hypothesis.score = visible fraction (1 - occlusion; 0..1), pose.pose
//                            .position = the object's base centre in the map frame
//   subscribes
//     /cmd_vel               geometry_msgs/msg/Twist         keep_last 10 (linear.x, angular.z; held until
//                                                            the next message)
//     /arm/joint_trajectory  trajectory_msgs/msg/JointTrajectory keep_last 10, reliable: replaces the arm's
//                            trajectory (positions and time_from_start are used; velocity and
//                            acceleration limits are enforced, out-of-limit points clamped with a warning,
//                            invalid trajectories rejected with an error log)
//   services
//     ~/teleport             std_srvs/srv/Trigger            places the robot at scan pose
//                            `teleport_pose` of desk `teleport_desk` (parameters, settable at run time);
//                            fails (success = false) for a pose that is not free. Odometry restarts at 0
//                            (the odom frame is re-anchored at the new pose).
//     ~/sweep                mantis_msgs/srv/Scan            renders a laser sweep at the current camera pose
//                            (frame_count 0 = sweep_frames) and starts publishing its frames; replies
//                            at once with sweep_id (success = false while another sweep is running)
//   parameters
//     world            string  ""       world YAML (absolute path; "" = the installed office4.yaml)
//     robot_urdf       string  ""       robot URDF ("" = the installed mantis.urdf)
//     rate_hz          double  50       simulation steps per simulated second (fixed step 1/rate_hz)
//     real_time_factor double  1.0      simulated seconds per wall second (timers run at rate_hz * rtf)
//     seed             int     0        noise seed (odometry slip, LIDAR, scanner frames)
//     start_x, start_y double  0 [m], start_yaw double 0 [rad]   initial base pose in the map;
//     use_desk_start   bool    true     start at desk 0's first scan pose instead of start_x/y/yaw
//     teleport_desk    int     0        desk index for ~/teleport
//     teleport_pose    int     0        scan-pose index of that desk
//     sweep_frames     int     600      laser frames per sweep
//     render_threads   int     2        Embree / sweep threads
//     camera_rate_hz   double  0        camera image rate in simulated Hz (0 = no camera stream)
//     lidar_rate_hz    double  10       /scan rate in simulated Hz
//     publish_map_tf   bool    true     publish map -> odom on /tf (true pose; no localiser needed)
//
// The simulated clock starts at 0 and advances by exactly 1/rate_hz per step; every stamp is on it.
// Stripe frames of a sweep are stamped start + index * frame_period (0.01 s) and published at that
// pace scaled by real_time_factor. The frames carry the encoder angle (stage_angle) and ticks only:
// the true and nominal laser planes stay inside the simulator.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "mantis_runtime/node.hpp"
#include "mantis_runtime/node_options.hpp"

namespace mantis_sim
{

class SimWorld : public mantis::Node
{
public:
  struct Params
  {
    std::string world;
    std::string robot_urdf;
    double rate_hz = 50.0;
    double real_time_factor = 1.0;
    int64_t seed = 0;
    double start_x = 0.0;
    double start_y = 0.0;
    double start_yaw = 0.0;
    bool use_desk_start = true;
    int64_t teleport_desk = 0;
    int64_t teleport_pose = 0;
    int64_t sweep_frames = 600;
    int64_t render_threads = 2;
    double camera_rate_hz = 0.0;
    double lidar_rate_hz = 10.0;
    bool publish_map_tf = true;
  };

  explicit SimWorld(const mantis::NodeOptions & options);
  ~SimWorld() override;

  /// Test hook: addresses of the StripeFrame objects handed to publish() in the last sweep.
  std::vector<const void *> published_frame_addresses() const;
  /// True pose of the base in the map (x, y, yaw); evaluation only.
  std::vector<double> true_pose() const;

private:
  struct State;
  static Params declare_params(mantis::Node & node);
  void step();
  void publish_frame();
  void publish_ground_truth();
  Params params_;
  std::unique_ptr<State> state_;
};

/// The world file used when the `world` parameter is empty.
std::string default_world_path();
/// The robot URDF used when the `robot_urdf` parameter is empty.
std::string default_robot_urdf_path();

}  // namespace mantis_sim
