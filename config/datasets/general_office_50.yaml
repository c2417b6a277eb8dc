# Generalisation test set (issue 9): disjoint from bench_office_150 -- other seeds (52000 + k) and
# other generated worlds (two-office layouts, so other rooms, desks and object placements).
# Train on bench_office_150, evaluate here with `mantis detect eval --dataset DIR --models DIR`.
# Never tune on it.
name: general_office_50
generator: mantis_sim_desk_scenes/1
description: "general_office_50: 50 simulated desk scenes from two-office worlds (generalisation test)"
seed: 52000
scenes: 50
frames: 600
world_offices: 2
mugs_per_office: 6
cups_per_office: 4
staplers_per_office: 3
distractors_per_desk: 4
pose_jitter_m: 0.12
yaw_jitter_rad: 0.15
min_box_side: 12
difficult_occlusion: 0.6
