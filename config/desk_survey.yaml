# Parameters of mantis_inventory::DeskSurvey (see
# src/mantis_inventory/include/mantis_inventory/components/desk_survey.hpp).
desk_survey:
  ros__parameters:
    world: ""                   # "" = installed share/mantis_sim/worlds/office4.yaml
    office: ""                  # room id; "" = office of the first annotated desk; "all" = all desks
    poses_per_desk: 1           # 0 = every annotated scan pose
    output_dir: output/desk_survey
    shutdown_when_done: true    # the container (and `mantis launch`) exits when the survey is done
    sim_node: /sim_world
    scan_service: /scanner_driver/scan
    detector_label: patch_3d    # must match detector_node's detector / baseline_detector
    baseline_label: patch_2d
    classes: [mug, cup, stapler]
    class_aliases: ["paper_cup=cup"]
    min_box_side: 12            # [px] smaller ground truth is not counted (as the detection datasets)
    max_occlusion: 0.6          # more occluded ground truth is not counted
    iou_threshold: 0.5
    settle_s: 0.3               # [s] after a teleport
    scan_timeout_s: 180.0       # [s] wall, per attempt
    scan_retries: 1
    start_delay_s: 1.0          # [s]
    start_timeout_s: 120.0      # [s] give up when the pipeline is not up by then
    map_pixels_per_metre: 60.0
