#!/usr/bin/env bash
# The most complete demo available today (see README "Status"). The desk-survey pipeline
# (components in one container, fusion, detection, report) is not built yet; this runs its
# first stage end to end: the robot's line-laser scanner sweeps desks of the simulated
# office (600 stripe frames each), the scanner library turns each sweep into a registered
# depth image frame by frame, and the result is scored against the simulator's ground truth.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${MANTIS_OUTPUT:-$ROOT/output/scan_demo}"
echo "[run] NOTE: the full desk survey (issue 10) does not exist yet; running the scanner demo."
echo "[run] world: $ROOT/config/worlds/office4.yaml"
echo "[run] calibrated laser geometry:"
mantis scan-demo --world "$ROOT/config/worlds/office4.yaml" --desks 8 --out "$OUT"
echo "[run] the same sweeps with the nominal (uncalibrated) geometry, for comparison:"
mantis scan-demo --world "$ROOT/config/worlds/office4.yaml" --desks 2 --nominal --out "$OUT/nominal"
echo "[run] outputs: $OUT (camera image, scanned depth and true depth per desk)"
