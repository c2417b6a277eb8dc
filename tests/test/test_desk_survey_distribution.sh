#!/usr/bin/env bash
# The desk survey run as processes, three times:
#  1. one container: every component in one process;
#  2. the same launch file with the detector moved into its second container process (the one
#     argument detector_container:=/detector_container): the survey's detections (class,
#     probability, box, outcome, map position, per scan, main detector and baseline) must equal
#     run 1's;
#  3. faults, one container again: a detector whose model directory lacks the manifest, and one
#     whose directory lacks a model file, fail to load with an error naming the file while the
#     container keeps running; the detector is unloaded after the first of four scans, a scan is
#     fused without it, it is loaded again, and the survey finishes with every scan done (the
#     scan that had no detector is retried).
#   test_desk_survey_distribution.sh LAUNCH MODELS_DIR [LAUNCH_ARGS...]
# LAUNCH_ARGS (name:=value) go to every run (short sweeps, a fixed MRF iteration count).
# $MANTIS_TEST_MODELS_DIR, when set, replaces MODELS_DIR (the detector's model set).
set -u
LAUNCH="$1"; MODELS="${MANTIS_TEST_MODELS_DIR:-$2}"; shift 2; ARGS=("$@")
command -v mantis > /dev/null || { echo "FAIL: 'mantis' is not on PATH (source install/setup.bash)"; exit 1; }
if [ ! -f "$MODELS/manifest.yaml" ]; then
  echo "SKIP: no trained detector models ($MODELS/manifest.yaml)"; exit 77
fi
export ROS_DOMAIN_ID=$(( 140 + $$ % 20 ))
export ROS_LOCALHOST_ONLY=1
work=$(mktemp -d)
launch_pid=""
cleanup() {
  [ -n "$launch_pid" ] && kill -INT "$launch_pid" 2> /dev/null && wait "$launch_pid"
  rm -rf "$work"
}
trap cleanup EXIT
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
# Polls a command until its output matches a pattern (at most $3 tries, one per second) while
# the launch runs.
wait_for() {
  local i
  for ((i = 0; i < $3; ++i)); do
    if [[ "$(eval "$1" 2>&1)" == *$2* ]]; then return 0; fi
    kill -0 "$launch_pid" 2> /dev/null || return 1
    sleep 1
  done
  return 1
}
# Waits (at most $1 s) for the survey container to finish: it shuts down when the survey is done.
wait_survey_done() {
  local log="$2" i
  for ((i = 0; i < $1; ++i)); do
    grep -q "process\[desk_survey_container-[0-9]*\]: finished cleanly" "$log" && return 0
    kill -0 "$launch_pid" 2> /dev/null || break
    sleep 1
  done
  grep -q "process\[desk_survey_container-[0-9]*\]: finished cleanly" "$log"
}
stop_launch() {
  kill -INT "$launch_pid" 2> /dev/null; wait "$launch_pid"; local rc=$?; launch_pid=""; return $rc
}
# The detections of a report, without timings: one JSON line per scan.
detections() {
  python3 - "$1" << 'PY'
import json, sys
r = json.load(open(sys.argv[1]))
keep = ("class", "probability", "bbox", "outcome", "truth", "map")
for s in r["scans"]:
    print(json.dumps({"desk": s["desk"], "pose": s["pose"], "ok": s["ok"],
                      "detections": [{k: d.get(k) for k in keep} for d in s["detections"]],
                      "baseline": [{k: d.get(k) for k in keep} for d in s["baseline"]]},
                     sort_keys=True))
PY
}

# ---- 1. one container
mantis launch "$LAUNCH" "${ARGS[@]}" output_dir:="$work/one" models_dir:="$MODELS" > "$work/one.log" 2>&1 &
launch_pid=$!
wait "$launch_pid"; rc=$?; launch_pid=""
check "one container: the survey finishes with status 0" '[[ $rc -eq 0 ]]'
check "one container: report.json written" '[[ -f "$work/one/report.json" ]]'
[ -f "$work/one/report.json" ] || { tail -40 "$work/one.log"; exit 1; }
one=$(detections "$work/one/report.json")
scans=$(echo "$one" | wc -l)
check "one container: every scan done" '[[ $scans -ge 2 && $(echo "$one" | grep -c "\"ok\": true") -eq $scans ]]'
check "one container: something detected (the comparison is not vacuous)" '[[ "$one" == *"\"class\": "* ]]'

# ---- 2. detector in a second container
mantis launch "$LAUNCH" "${ARGS[@]}" detector_container:=/detector_container \
  output_dir:="$work/two" models_dir:="$MODELS" > "$work/two.log" 2>&1 &
launch_pid=$!
wait_survey_done 300 "$work/two.log"; done_rc=$?
check "two containers: the survey finishes" '[[ $done_rc -eq 0 ]]'
check "two containers: the detector ran in its own process" 'grep -q "\[detector_container\].*loaded mantis_detection::DetectorNode" "$work/two.log"'
stop_launch; rc=$?
check "two containers: both containers stop cleanly" '[[ $rc -eq 0 ]]'
if [ -f "$work/two/report.json" ]; then
  two=$(detections "$work/two/report.json")
  check "two containers: the same detections as one container" '[[ "$two" == "$one" ]]'
  [[ "$two" == "$one" ]] || diff <(echo "$one") <(echo "$two")
else
  check "two containers: report.json written" 'false'
fi

# ---- 3. faults (one container)
mkdir -p "$work/fault_models"
cp "$MODELS"/* "$work/fault_models/"
victim=$(ls "$work/fault_models" | grep -v '^manifest.yaml$' | head -1)
rm "$work/fault_models/$victim"
# office01: four scan poses (desk02 has three), so scans remain after the detector is unloaded.
# Two retries: the scan caught by the unload is retried once the detector is back.
mantis launch "$LAUNCH" "${ARGS[@]}" output_dir:="$work/fault" models_dir:="$MODELS" office:=office01 poses_per_desk:=0 \
  scan_timeout_s:=15.0 scan_retries:=2 \
  > "$work/fault.log" 2>&1 &
launch_pid=$!
C=/desk_survey_container
wait_for "mantis component list $C" "/desk_survey" 60
out=$(mantis component load $C mantis_detection mantis_detection::DetectorNode -n no_manifest \
  -p models_dir:="$work/no_such_models" 2>&1); rc=$?
check "missing manifest: the load fails naming the file" '[[ $rc -ne 0 && "$out" == *"$work/no_such_models/manifest.yaml"* ]]'
out=$(mantis component load $C mantis_detection mantis_detection::DetectorNode -n no_model_file \
  -p models_dir:="$work/fault_models" 2>&1); rc=$?
check "missing model file: the load fails naming $victim" '[[ $rc -ne 0 && "$out" == *"$victim"* ]]'
check "the container keeps running after the failed loads" 'kill -0 $launch_pid'
out=$(mantis component list $C 2>&1)
check "the failed loads left no component behind" '[[ "$out" != *"no_manifest"* && "$out" != *"no_model_file"* ]]'

wait_for "cat $work/fault.log" "scan 1/4 desk" 180
check "the first of four scans is done with the detector" 'grep -q "scan 1/4 desk" "$work/fault.log"'
id=$(mantis component list $C 2>&1 | sed -n 's|^ *\([0-9][0-9]*\) */detector_node$|\1|p')
out=$(mantis component unload $C "$id" 2>&1); rc=$?
check "the detector unloads mid-survey" '[[ $rc -eq 0 && -n "$id" ]]'
check "component list no longer shows the detector" '[[ "$(mantis component list $C 2>&1)" != *"/detector_node"* ]]'
# A scan goes through the scanner and fusion while no detector is loaded.
out=$(timeout 60 mantis topic echo --once --no-arr /fusion/planes 2>&1); rc=$?
check "a scan is fused while the detector is away" '[[ $rc -eq 0 ]]'
out=$(mantis component load $C mantis_detection mantis_detection::DetectorNode -n detector_node \
  -p models_dir:="$MODELS" 2>&1); rc=$?
check "the detector loads again" '[[ $rc -eq 0 && "$out" == *"/detector_node"* ]]'
wait "$launch_pid"; rc=$?; launch_pid=""
check "faults: the survey finishes with status 0" '[[ $rc -eq 0 ]]'
check "faults: the scan without a detector was retried" 'grep -q "retrying" "$work/fault.log"'
if [ -f "$work/fault/report.json" ]; then
  fault=$(detections "$work/fault/report.json")
  n=$(echo "$fault" | wc -l)
  check "faults: all four scans done" '[[ $n -eq 4 && $(echo "$fault" | grep -c "\"ok\": true") -eq 4 ]]'
else
  check "faults: report.json written" 'false'
fi

if [ $fail -ne 0 ]; then
  for f in one two fault; do echo "--- $f.log"; tail -30 "$work/$f.log"; done
fi
exit $fail
