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
  command: mantis detect train --dataset /work/data_gen/train_450 --out /work/data_gen/models_s8 --seed 1 --cross-fit-folds 5 --calibration-scenes 225 --figures-definition config/datasets/bench_office_150.yaml --figures-seed 99000 --figures-scenes 4
  seed: 1
  dataset: /work/data_gen/train_450
  dataset_definition: train_office_450
  training_scenes: 450
  training_seconds:
    cup: 154.7333112
    mug: 154.0516705
    stapler: 259.5305472
evaluation:
  scene_set: definition bench_office_150 with seed 99000 and 4 scenes (mantis detect dataset --definition config/datasets/bench_office_150.yaml --seed/--scenes overridden)
  definition_file: config/datasets/bench_office_150.yaml
  seed: 99000
  scenes: 4
  frames: 600
  world_offices: 1
  figures:
    - {class: cup, detector: patch_2d, ap: 0.8051948052, max_f1: 0.8571428571}
    - {class: mug, detector: patch_2d, ap: 0.903907496, max_f1: 0.8421052632}
    - {class: stapler, detector: patch_2d, ap: 0.1515151515, max_f1: 0.3333333333}
    - {class: cup, detector: patch_3d, ap: 0.75, max_f1: 0.8}
    - {class: mug, detector: patch_3d, ap: 0.9376623377, max_f1: 0.9}
    - {class: stapler, detector: patch_3d, ap: 0.09756097561, max_f1: 0.2857142857}
    - {class: cup, detector: features_3d, ap: 0.6818181818, max_f1: 0.7692307692}
    - {class: mug, detector: features_3d, ap: 0.6044818893, max_f1: 0.6315789474}
    - {class: stapler, detector: features_3d, ap: 0.01731601732, max_f1: 0.08333333333}
    - {class: cup, detector: combined, ap: 0.7792207792, max_f1: 0.8571428571}
    - {class: mug, detector: combined, ap: 0.9574970484, max_f1: 0.8888888889}
    - {class: stapler, detector: combined, ap: 0.1300097752, max_f1: 0.3333333333}
