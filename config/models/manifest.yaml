format: mantis_detection_models/1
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
  command: mantis detect train --dataset /work/data_gen/bench_office_150 --out /work/data_gen/models_bench_v1 --seed 1 --figures-definition config/datasets/bench_office_150.yaml --figures-seed 99000 --figures-scenes 4
  seed: 1
  dataset: /work/data_gen/bench_office_150
  dataset_definition: bench_office_150
  training_scenes: 150
  training_seconds:
    cup: 256.1097511
    mug: 150.6926315
    stapler: 402.7365235
evaluation:
  scene_set: definition bench_office_150 with seed 99000 and 4 scenes (mantis detect dataset --definition config/datasets/bench_office_150.yaml --seed/--scenes overridden)
  definition_file: config/datasets/bench_office_150.yaml
  seed: 99000
  scenes: 4
  frames: 600
  world_offices: 1
  figures:
    - {class: cup, detector: patch_2d, ap: 0.9454545455, max_f1: 0.9230769231}
    - {class: mug, detector: patch_2d, ap: 0.7715639975, max_f1: 0.6666666667}
    - {class: stapler, detector: patch_2d, ap: 0.05587218537, max_f1: 0.2}
    - {class: cup, detector: patch_3d, ap: 0.9393939394, max_f1: 0.875}
    - {class: mug, detector: patch_3d, ap: 0.8675324675, max_f1: 0.8}
    - {class: stapler, detector: patch_3d, ap: 0.01515151515, max_f1: 0.07407407407}
    - {class: cup, detector: features_3d, ap: 0.8403263403, max_f1: 0.7692307692}
    - {class: mug, detector: features_3d, ap: 0.218262987, max_f1: 0.3157894737}
    - {class: stapler, detector: features_3d, ap: 0.0405946255, max_f1: 0.1333333333}
    - {class: cup, detector: combined, ap: 1, max_f1: 1}
    - {class: mug, detector: combined, ap: 0.8050846213, max_f1: 0.7777777778}
    - {class: stapler, detector: combined, ap: 0.1881606765, max_f1: 0.4}
