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
  command: mantis detect train --dataset /work/data_gen/train_450 --out /work/data_gen/m_rb --seed 1 --cross-fit-folds 5 --calibration-scenes 225 --figures-definition config/datasets/bench_office_150.yaml --figures-seed 99000 --figures-scenes 4
  seed: 1
  dataset: /work/data_gen/train_450
  dataset_definition: train_office_450
  training_scenes: 450
  training_seconds:
    cup: 158.0225192
    mug: 161.5206214
    stapler: 270.579864
evaluation:
  scene_set: definition bench_office_150 with seed 99000 and 4 scenes (mantis detect dataset --definition config/datasets/bench_office_150.yaml --seed/--scenes overridden)
  definition_file: config/datasets/bench_office_150.yaml
  seed: 99000
  scenes: 4
  frames: 600
  world_offices: 1
  figures:
    - {class: cup, detector: patch_2d, ap: 0.7687165775, max_f1: 0.8}
    - {class: mug, detector: patch_2d, ap: 0.9372950282, max_f1: 0.8571428571}
    - {class: stapler, detector: patch_2d, ap: 0.02797202797, max_f1: 0.125}
    - {class: cup, detector: patch_3d, ap: 1, max_f1: 1}
    - {class: mug, detector: patch_3d, ap: 1, max_f1: 1}
    - {class: stapler, detector: patch_3d, ap: 0.03305785124, max_f1: 0.1428571429}
    - {class: cup, detector: features_3d, ap: 0.662745098, max_f1: 0.7058823529}
    - {class: mug, detector: features_3d, ap: 0.614287886, max_f1: 0.5882352941}
    - {class: stapler, detector: features_3d, ap: 0.07713498623, max_f1: 0.2222222222}
    - {class: cup, detector: combined, ap: 1, max_f1: 1}
    - {class: mug, detector: combined, ap: 0.9699300699, max_f1: 0.9}
    - {class: stapler, detector: combined, ap: 0.09090909091, max_f1: 0.2857142857}
