# Parameters of mantis_scanner::ScannerDriver (see
# src/mantis_scanner/include/mantis_scanner/components/scanner_driver.hpp).
scanner_driver:
  ros__parameters:
    # camera_info_file / laser_file default to the installed
    # share/mantis_scanner/config/sim_camera.yaml and sim_laser.yaml (the launch file sets them).
    device: sim               # sim | recorded
    recorded_folder: ""
    recorded_degrees_per_number: 1.0
    sweep_service: /sim_world/sweep
    min_contrast: 20.0        # grey levels
    max_width_px: 20.0        # px
    gap_threshold_m: 0.02     # m
    roi_half_width_px: 24     # px
    threads: 2
