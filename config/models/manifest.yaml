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
  command: mantis detect train --dataset /work/data_gen/bench_office_150 --out /work/data_gen/models_bench_v2 --seed 1 --figures-definition config/datasets/bench_office_150.yaml --figures-seed 99000 --figures-scenes 4
  seed: 1
  dataset: /work/data_gen/bench_office_150
  dataset_definition: bench_office_150
  training_scenes: 150
  training_seconds:
    cup: 151.5168348
    mug: 132.4273482
    stapler: 289.4408924
evaluation:
  scene_set: definition bench_office_150 with seed 99000 and 4 scenes (mantis detect dataset --definition config/datasets/bench_office_150.yaml --seed/--scenes overridden)
  definition_file: config/datasets/bench_office_150.yaml
  seed: 99000
  scenes: 4
  frames: 600
  world_offices: 1
  figures:
    - {class: cup, detector: patch_2d, ap: 0.9595959596, max_f1: 0.9230769231}
    - {class: mug, detector: patch_2d, ap: 0.720784399, max_f1: 0.6666666667}
    - {class: stapler, detector: patch_2d, ap: 0.05071770335, max_f1: 0.1538461538}
    - {class: cup, detector: patch_3d, ap: 0.8282828283, max_f1: 0.7692307692}
    - {class: mug, detector: patch_3d, ap: 0.7739869558, max_f1: 0.7826086957}
    - {class: stapler, detector: patch_3d, ap: 0.09477756286, max_f1: 0.2857142857}
    - {class: cup, detector: features_3d, ap: 0.4317660949, max_f1: 0.5714285714}
    - {class: mug, detector: features_3d, ap: 0.1833870483, max_f1: 0.32}
    - {class: stapler, detector: features_3d, ap: 0.01696969697, max_f1: 0.05128205128}
    - {class: cup, detector: combined, ap: 0.9772727273, max_f1: 0.9333333333}
    - {class: mug, detector: combined, ap: 0.7912279292, max_f1: 0.75}
    - {class: stapler, detector: combined, ap: 0.08342245989, max_f1: 0.25}
