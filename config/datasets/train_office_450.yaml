# Training scenes for the shipped models (issue 9): disjoint from bench_office_150 (seeds 9100..9249)
# and general_office_50 (seeds 52000..52049), same generator settings as bench_office_150, so the
# benchmark is scored on scenes no shipped model saw. Scene k has seed 300000 + k.
# Reproduce with:  mantis detect dataset --definition config/datasets/train_office_450.yaml --out DIR
name: train_office_450
generator: mantis_sim_desk_scenes/1
description: "train_office_450: 450 simulated cluttered desk scenes for training (mug, cup, stapler + distractors)"
seed: 300000
scenes: 450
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
