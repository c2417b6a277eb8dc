# Parameters of mantis_sim::SimWorld (see src/mantis_sim/include/mantis_sim/components/sim_world.hpp).
sim_world:
  ros__parameters:
    world: ""               # "" = installed share/mantis_sim/worlds/office4.yaml
    rate_hz: 50.0           # fixed simulation step 1/rate_hz [s]
    real_time_factor: 1.0
    seed: 0
    use_desk_start: true    # start at desk 0's first scan pose
    start_x: 0.0            # [m], used when use_desk_start is false
    start_y: 0.0
    start_yaw: 0.0          # [rad]
    teleport_desk: 0
    teleport_pose: 0
    sweep_frames: 600
    render_threads: 2
    camera_rate_hz: 0.0     # 0 = no camera stream
    lidar_rate_hz: 10.0
    publish_map_tf: true    # map -> odom on /tf from the true pose (the simulator as localiser)
