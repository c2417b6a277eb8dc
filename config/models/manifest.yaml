format: mantis_detection_models/2
classes: [mug, cup, stapler]
models:
  mug:
    patch_2d: mug_patch_2d.yaml
    patch_3d: mug_patch_3d.yaml
    features_3d: mug_features_3d.yaml
    combined: mug_combined.yaml
  cup:
    patch_2d: cup_patch_2d.yaml
    patch_3d: cup_patch_3d.yaml
    features_3d: cup_features_3d.yaml
    combined: cup_combined.yaml
  stapler:
    patch_2d: stapler_patch_2d.yaml
    patch_3d: stapler_patch_3d.yaml
    features_3d: stapler_features_3d.yaml
    combined: stapler_combined.yaml
provenance:
  command: mantis detect train --dataset /work/data_gen/train_450 --out /work/data_gen/m_vote --seed 1 --cross-fit-folds 5 --calibration-scenes 225 --figures-definition config/datasets/bench_office_150.yaml --figures-seed 99000 --figures-scenes 4
  seed: 1
  dataset: /work/data_gen/train_450
  dataset_definition: train_office_450
  training_scenes: 450
  training_seconds:
    cup: 344.6673209
    mug: 374.7942716
    stapler: 603.9330473
evaluation:
  scene_set: definition bench_office_150 with seed 99000 and 4 scenes (mantis detect dataset --definition config/datasets/bench_office_150.yaml --seed/--scenes overridden)
  definition_file: config/datasets/bench_office_150.yaml
  seed: 99000
  scenes: 4
  frames: 600
  world_offices: 1
  figures:
    - {class: cup, detector: patch_2d, ap: 0.9772727273, max_f1: 0.9333333333}
    - {class: mug, detector: patch_2d, ap: 0.8818181818, max_f1: 0.8}
    - {class: stapler, detector: patch_2d, ap: 0.5714285714, max_f1: 0.6666666667}
    - {class: cup, detector: patch_3d, ap: 1, max_f1: 1}
    - {class: mug, detector: patch_3d, ap: 0.9090909091, max_f1: 0.9473684211}
    - {class: stapler, detector: patch_3d, ap: 0.5454545455, max_f1: 0.6666666667}
    - {class: cup, detector: features_3d, ap: 0.6818181818, max_f1: 0.8}
    - {class: mug, detector: features_3d, ap: 0.6666666667, max_f1: 0.7}
    - {class: stapler, detector: features_3d, ap: 0.1068439757, max_f1: 0.25}
    - {class: cup, detector: combined, ap: 1, max_f1: 1}
    - {class: mug, detector: combined, ap: 0.9, max_f1: 0.9}
    - {class: stapler, detector: combined, ap: 0.4242424242, max_f1: 0.6666666667}
