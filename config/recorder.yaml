# Parameters of mantis_bag::RecorderNode in the desk survey (see
# src/mantis_bag/include/mantis_bag/recorder_node.hpp). The launch file sets `uri`.
recorder:
  ros__parameters:
    topics: [/scanner/stripe_frames, /scanner/sweep_info, /camera/image_raw, /camera/camera_info,
             /tf, /tf_static, /detections, /detections_3d, /detections_baseline, /sim/ground_truth]
    compression: zstd
