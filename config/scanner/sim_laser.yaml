# Calibrated in simulation by (see src/mantis_scanner/tools/sim_calibrate.cpp):
#   mantis-scanner-sim-calibrate --world config/worlds/office4.yaml --desks 4 --every 5 \
#     --camera-out config/scanner/sim_camera.yaml --laser-out config/scanner/sim_laser.yaml
# Laser stage fitted to 312 planes measured from stripe points lifted with ground-truth depth (axis rms 0.130 mm).
# Laser plane n.x + d = 0 in the camera optical frame (metres).
plane:
  normal: [-0.730628536003, 0.00218185422617, -0.682771690896]
  d: 0.222542440939
stage:
  axis_point: [0.301982204473, 2.61161176333e-05, 0.00303873773082]
  axis_direction: [-0.00012061341224, 0.999994240169, 0.00339191395286]
  angle_offset_rad: 0.756566922216
  encoder_scale_rad_per_tick: 0.000383495619649
fit:
  rms_mm: 0.107573211765
  points: 96336
