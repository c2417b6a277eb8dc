# The desk survey (issue 10): one container holding the whole perception pipeline, every stage a
# component, images and stripe frames handed over zero-copy (use_intra_process_comms).
#
#   sim_world (SimWorld) --stripe frames--> scanner_driver (ScannerDriver) --image, cloud-->
#   fusion_node (FusionNode, input: points) --depth, planes--> detector_node (DetectorNode) --detections-->
#   desk_survey (DeskSurvey: teleports the robot to each desk of the office, scans, scores the
#   detections against the simulator's ground truth, writes report.json, map.png, scans/*.png)
#   recorder (RecorderNode): stripe frames, camera image/info, tf, detections -> OUTPUT/bag
#
#   mantis launch launch_scripts/desk_survey.launch.yaml output_dir:=/tmp/survey office:=office00
#
# Reproducible runs (the system tests): mrf_iterations:=N fuses with a fixed number of MRF
# iterations instead of the time budget, so two runs give bit-identical depth; sweep_frames:=150
# makes sweeps short.
#
# Placement: the detector is loaded with load_composable_node into $(arg detector_container);
# detector_container:=/detector_container moves it into the second container process (its
# inputs then travel over DDS), with no other change:
#   mantis launch launch_scripts/desk_survey.launch.yaml detector_container:=/detector_container
#
# Several hosts: host:=perception runs only desk_survey_container (simulator, scanner, fusion,
# recorder, survey), host:=detector only detector_container with the detector; with
# detector_container:=/detector_container on both, one command per machine splits the survey
# (DDS discovery finds the other side; see src/mantis_rmw/MULTI_HOST.md):
#   host A: mantis launch launch_scripts/desk_survey.launch.yaml host:=perception detector_container:=/detector_container
#   host B: mantis launch launch_scripts/desk_survey.launch.yaml host:=detector detector_container:=/detector_container
#
# Exit: desk_survey shuts the container down when the survey is done (shutdown_when_done in
# config/desk_survey.yaml); the container has on_exit: shutdown, so the second container stops
# too and `mantis launch` returns with status 0; Ctrl-C stops it earlier.
# output_dir must not hold a bag from an earlier run (the recorder refuses to overwrite one).
launch:
- arg: {name: output_dir, default: "output/desk_survey", description: "report, figures and bag"}
- arg: {name: office, default: "", description: "room id to survey ('' = office of the first annotated desk, 'all' = every desk)"}
- arg: {name: real_time_factor, default: "1.0", description: "simulated seconds per wall second"}
- arg: {name: world, default: "$(find-pkg-share mantis_sim)/worlds/office4.yaml", description: "world YAML"}
- arg: {name: poses_per_desk, default: "1", description: "scan poses per desk (0 = all annotated)"}
- arg: {name: sweep_frames, default: "600", description: "laser frames per sweep"}
- arg: {name: mrf_iterations, default: "0", description: "full-scale CG iterations of the fusion MRF (0 = its time budget)"}
- arg: {name: fusion_input, default: "points", description: "FusionNode input: points (the organised /scanner/points cloud) or depth (/scanner/depth); same results"}
- arg: {name: models_dir, default: "", description: "detector model set ('' = the installed one)"}
- arg: {name: scan_timeout_s, default: "180.0", description: "wall seconds a scan may take before a retry"}
- arg: {name: scan_retries, default: "1", description: "retries of a scan whose results do not all arrive"}
- arg: {name: shutdown_when_done, default: "true", description: "stop the containers when the survey is done"}
- arg: {name: detector_container, default: "/desk_survey_container", description: "container of the detector: /desk_survey_container (composed, zero-copy) or /detector_container (a second process)"}
- arg: {name: host, default: "all", choices: [all, perception, detector], description: "what this machine runs: all, perception (desk_survey_container) or detector (detector_container and the detector)"}
- node_container:
    pkg: mantis_container
    exec: mantis_container
    name: desk_survey_container
    namespace: /
    unless: $(equals $(arg host) detector)
    on_exit: shutdown
    composable_node:
    - pkg: mantis_sim
      plugin: mantis_sim::SimWorld
      name: sim_world
      param:
      - {from: "$(find-pkg-share mantis_sim)/config/sim_world.yaml"}
      - {name: world, value: "$(arg world)"}
      - {name: sweep_frames, value: "$(arg sweep_frames)"}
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
    - pkg: mantis_fusion
      plugin: mantis_fusion::FusionNode
      name: fusion_node
      param:
      - {name: input, value: "$(arg fusion_input)"}
      - {name: mrf.max_cg_iterations, value: "$(arg mrf_iterations)"}
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
    - pkg: mantis_bag
      plugin: mantis_bag::RecorderNode
      name: recorder
      param:
      - {from: "$(find-pkg-share mantis_inventory)/config/recorder.yaml"}
      - {name: uri, value: "$(arg output_dir)/bag"}
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
    - pkg: mantis_inventory
      plugin: mantis_inventory::DeskSurvey
      name: desk_survey
      param:
      - {from: "$(find-pkg-share mantis_inventory)/config/desk_survey.yaml"}
      - {name: world, value: "$(arg world)"}
      - {name: office, value: "$(arg office)"}
      - {name: output_dir, value: "$(arg output_dir)"}
      - {name: poses_per_desk, value: "$(arg poses_per_desk)"}
      - {name: scan_timeout_s, value: "$(arg scan_timeout_s)"}
      - {name: scan_retries, value: "$(arg scan_retries)"}
      - {name: shutdown_when_done, value: "$(arg shutdown_when_done)"}
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
- node_container: {pkg: mantis_container, exec: mantis_container, name: detector_container, namespace: /,
    unless: $(equals $(arg host) perception)}
- load_composable_node:
    target: $(arg detector_container)
    unless: $(equals $(arg host) perception)
    composable_node:
    - pkg: mantis_detection
      plugin: mantis_detection::DetectorNode
      name: detector_node
      param:
      - {from: "$(find-pkg-share mantis_detection)/config/detector.yaml"}
      - {name: models_dir, value: "$(arg models_dir)"}
      extra_arg: [{name: use_intra_process_comms, value: "true"}]
