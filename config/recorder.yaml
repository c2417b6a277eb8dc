# Parameters of mantis_bag::RecorderNode in the desk survey (see
# src/mantis_bag/include/mantis_bag/recorder_node.hpp). The launch file sets `uri`.
recorder:
  ros__parameters:
    topics: [/scanner/stripe_frames, /scanner/sweep_info, /camera/image_raw, /camera/camera_info,
             /tf, /tf_static, /detections, /detections_3d, /detections_baseline, /sim/ground_truth]
    compression: zstd
    # Compression on the recorder's own low-priority thread: the container's executor never waits
    # for zstd, and the cores go to fusion and detection first (the writer catches up afterwards).
    background_writer: true
    writer_nice: 19
    max_queued_mb: 512
