#!/usr/bin/env bash
# `mantis-detect eval --models ... --save-detections DIR` writes each detector's detections in the
# DATASET_FORMAT.md layout: scored again with `eval --detections ... --ground-truth dataset.json`
# they give the same AP and max F1 per class as the first evaluation printed.
# Usage: test_cli_save_detections.sh MANTIS_DETECT MODELS_DIR
set -euo pipefail
cli=$1
models=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$cli" dataset --scenes 2 --seed 77000 --out "$work/ds" 2> "$work/dataset.log"
"$cli" eval --dataset "$work/ds" --models "$models" --json --save-detections "$work/det" > "$work/all.json"
for det in patch_2d patch_3d features_3d combined; do
  "$cli" eval --detections "$work/det/detections_$det.json" --ground-truth "$work/ds/dataset.json" --json \
    --name "$det" > "$work/$det.json"
done
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
everything = json.load(open(f"{work}/all.json"))["classes"]
checked = 0
for det in ("patch_2d", "patch_3d", "features_3d", "combined"):
    again = json.load(open(f"{work}/{det}.json"))["classes"]
    for cls, by_det in everything.items():
        a, b = by_det[det], again[cls][det]
        for key in ("ap", "max_f1", "num_ground_truth", "num_detections", "true_positives"):
            if abs(a[key] - b[key]) > 1e-6:
                sys.exit(f"{det} {cls} {key}: {a[key]} from eval --models, {b[key]} from the saved detections")
        checked += 1
if checked != 12:
    sys.exit(f"expected 3 classes x 4 detectors, compared {checked}")
print(f"saved detections re-scored identically ({checked} class/detector pairs)")
PY
