#!/usr/bin/env bash
# The main job (issue 10): the desk survey in the simulated office. One container holds the
# simulator, scanner driver, fusion, detector, recorder and the survey; the robot is placed in
# front of each desk of one office, sweeps its line-laser scanner, fuses, detects mugs, cups and
# staplers, and the survey scores the 3-D detector and the 2-D-only baseline against the
# simulator's ground truth.
#
#   ./launch_scripts/demo.sh                      survey the first office of office4
#   MANTIS_OFFICE=all ./launch_scripts/demo.sh    every desk of the world
#   MANTIS_OUTPUT=/tmp/survey ./launch_scripts/demo.sh
#   MANTIS_SURVEY_TIMEOUT_S=900 (default) stops a survey that does not finish
#   MANTIS_DEMO=scan ./launch_scripts/demo.sh     the earlier scanner-only demo (mantis scan-demo)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WORLD="$ROOT/config/worlds/office4.yaml"

if [ "${MANTIS_DEMO:-survey}" = scan ]; then
  OUT="${MANTIS_OUTPUT:-$ROOT/output/scan_demo}"
  mantis scan-demo --world "$WORLD" --desks 8 --out "$OUT"
  echo "[run] outputs: $OUT (camera image, scanned depth and true depth per desk)"
  exit 0
fi

OUT="${MANTIS_OUTPUT:-$ROOT/output/desk_survey}"
OFFICE="${MANTIS_OFFICE:-}"
RTF="${MANTIS_REAL_TIME_FACTOR:-1.0}"
mkdir -p "$OUT"
# The recorder does not overwrite a bag; the survey rewrites its report and figures.
rm -rf "$OUT/bag" "$OUT/scans"
echo "[run] desk survey of ${OFFICE:-the first office} in $WORLD (real-time factor $RTF)"
start=$(date +%s)
set +e
# A component that fails to load leaves the container waiting: bound the run.
timeout --signal=INT --kill-after=30 "${MANTIS_SURVEY_TIMEOUT_S:-900}" \
  mantis launch "$ROOT/launch_scripts/desk_survey.launch.yaml" output_dir:="$OUT" office:="$OFFICE" \
  world:="$WORLD" real_time_factor:="$RTF" 2>&1 | tee "$OUT/survey.log"
status=${PIPESTATUS[0]}
set -e
echo "[run] survey finished in $(( $(date +%s) - start )) s (exit status $status)"
if [ ! -f "$OUT/report.json" ]; then
  echo "[run] ERROR: no report was written (see $OUT/survey.log)" >&2
  exit 1
fi
complete=$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["timing"]["scans"])' "$OUT/report.json")
if [ "$complete" = 0 ]; then
  echo "[run] ERROR: no scan completed (a component failed to load? see $OUT/survey.log)" >&2
  status=1
fi
echo "[run] outputs:"
echo "[run]   report      $OUT/report.json (tables, per-scan detections, timing, peak memory)"
echo "[run]   map figure  $OUT/map.png"
echo "[run]   scans       $OUT/scans/*.png (3-D detector left, 2-D baseline right)"
echo "[run]   bag         $OUT/bag (stripe frames, camera, tf, detections)"
echo "[run]   log         $OUT/survey.log"
exit "$status"
