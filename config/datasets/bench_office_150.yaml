# Frozen detection benchmark (issue 9): every figure of the detection evaluation is reported on it.
# Reproduce with:  mantis detect dataset --definition config/datasets/bench_office_150.yaml --out DIR
# Scene k (0..149) has seed 9100 + k: its own generated one-office world, desk, jittered scan pose
# and lighting, a 600-frame simulated laser sweep processed by the real scanner code, and fusion
# (MRF depth, normals, planes) as the pipeline does it. Do not change: generate a new definition.
name: bench_office_150
generator: mantis_sim_desk_scenes/1
description: "bench_office_150: 150 simulated cluttered desk scenes (mug, cup, stapler + distractors)"
seed: 9100
scenes: 150
frames: 600
world_offices: 1
mugs_per_office: 6
cups_per_office: 4
staplers_per_office: 3
distractors_per_desk: 4
pose_jitter_m: 0.12
yaw_jitter_rad: 0.15
min_box_side: 12
difficult_occlusion: 0.6
