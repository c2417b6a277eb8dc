# Parameters of mantis_detection::DetectorNode (see
# src/mantis_detection/include/mantis_detection/components/detector_node.hpp).
detector_node:
  ros__parameters:
    models_dir: ""               # "" = installed share/mantis_detection/models (config/models)
    detector: patch_3d           # patch_2d | patch_3d | features_3d | combined (patch_3d: within 0.03 F1 of combined, the fastest 3-D one; README figures)
    baseline_detector: patch_2d  # also published on /detections_baseline; "" = none
    # classes: [mug, cup, stapler]   # default (unset): every class of the manifest
    min_probability: 0.35        # cross-fitted calibrated probabilities; the F1-optimal threshold is about half the best F1 (Lipton et al. 2014), patch_3d max F1 0.70 mug / 0.81 cup (held-out scenes 100-149)
    depth_band_m: 0.12           # [m] depth band around the box's median depth for /detections_3d
    up_in_camera: [0.0, -0.852, -0.523]   # world up in the optical frame (as fusion_node)
    horizontal_tolerance_deg: 15.0        # support planes passed to the detectors: floor + horizontal
