# Desk scan in simulation: SimWorld and ScannerDriver composed in one container, so the 600
# stripe frames of a sweep go from the simulator to the driver zero-copy (same objects).
#   mantis launch launch_scripts/scan_desk.launch.yaml
#   then: call /scanner_driver/scan (mantis_msgs/srv/Scan); results on /scanner/depth, /scanner/points
launch:
- arg: {name: real_time_factor, default: "1.0", description: "simulated seconds per wall second"}
- node_container:
    pkg: mantis_container
    exec: mantis_container
    name: scan_desk
    namespace: /
    composable_node:
    - pkg: mantis_sim
      plugin: mantis_sim::SimWorld
      name: sim_world
      param:
      - {from: "$(find-pkg-share mantis_sim)/config/sim_world.yaml"}
      - {name: real_time_factor, value: "$(arg real_time_factor)"}
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
    - pkg: mantis_scanner
      plugin: mantis_scanner::ScannerDriver
      name: scanner_driver
      param:
      - {from: "$(find-pkg-share mantis_scanner)/config/scanner_driver.yaml"}
      - {name: camera_info_file, value: "$(find-pkg-share mantis_scanner)/config/sim_camera.yaml"}
      - {name: laser_file, value: "$(find-pkg-share mantis_scanner)/config/sim_laser.yaml"}
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
