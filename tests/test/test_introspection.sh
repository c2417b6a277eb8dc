#!/usr/bin/env bash
# Introspection of a running pipeline from another shell: with a launch file running as its own
# process, `mantis topic list` shows the pipeline topics, `mantis topic hz` reports a rate on the
# stripe frames while a sweep runs, `mantis topic echo --once` prints a depth image, and
# `mantis component list` shows the container's components.
#   test_introspection.sh LAUNCH_FILE CONTAINER "COMPONENTS..." "TOPICS..." [MODELS_DIR [LAUNCH_ARGS...]]
# /scanner_driver/scan is called once to start a sweep. With MODELS_DIR (a detector model set;
# $MANTIS_TEST_MODELS_DIR replaces it when set) the test is skipped (status 77) when it has no
# manifest.yaml. LAUNCH_ARGS (name:=value) go to `mantis launch`, with @WORK@ replaced by a fresh
# temporary folder and @MODELS@ by the model set.
set -u
LAUNCH_FILE="$1"; CONTAINER="$2"; COMPONENTS="$3"; TOPICS="$4"; MODELS="${5:-}"
shift $(( $# < 5 ? $# : 5 ))
[ -n "$MODELS" ] && MODELS="${MANTIS_TEST_MODELS_DIR:-$MODELS}"
SCAN=/scanner_driver/scan
command -v mantis > /dev/null || { echo "FAIL: 'mantis' is not on PATH (source install/setup.bash)"; exit 1; }
if [ -n "$MODELS" ] && [ ! -f "$MODELS/manifest.yaml" ]; then
  echo "SKIP: no trained detector models ($MODELS/manifest.yaml)"; exit 77
fi
export ROS_DOMAIN_ID=$(( 120 + $$ % 20 ))
export ROS_LOCALHOST_ONLY=1
work=$(mktemp -d)
launch_args=()
for a in "$@"; do a="${a//@WORK@/$work}"; launch_args+=("${a//@MODELS@/$MODELS}"); done
mantis launch "$LAUNCH_FILE" "${launch_args[@]}" > "$work/launch.log" 2>&1 &
launch_pid=$!
cleanup() {
  kill -INT "$launch_pid" 2> /dev/null && wait "$launch_pid"
  rm -rf "$work"
}
trap cleanup EXIT
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
# Polls a command until its output matches a pattern (at most $3 tries, one per second).
wait_for() {
  local i
  for ((i = 0; i < $3; ++i)); do
    if [[ "$(eval "$1" 2>&1)" == *$2* ]]; then return 0; fi
    kill -0 "$launch_pid" 2> /dev/null || return 1
    sleep 1
  done
  return 1
}
subscriptions() { mantis topic info "$1" 2>&1 | sed -n 's/^Subscription count: //p'; }

last_component="${COMPONENTS##* }"
wait_for "mantis component list $CONTAINER" "$last_component" 60 || {
  echo "FAIL: container $CONTAINER never listed $last_component"; cat "$work/launch.log"; exit 1; }

out=$(mantis component list 2>&1)
check "component list shows the container" '[[ "$out" == *"$CONTAINER"* ]]'
for c in $COMPONENTS; do
  check "component list shows $c" '[[ "$out" == *"  $c"* ]]'
done

out=$(mantis topic list -t 2>&1)
for t in $TOPICS; do
  check "topic list shows $t" '[[ "$out" == *"$t ["* ]]'
done
check "stripe frames have their type" '[[ "$out" == *"/scanner/stripe_frames [mantis_msgs/msg/StripeFrame]"* ]]'

# echo and hz subscribe before the sweep starts (their subscriptions appear in the graph).
frames_subs=$(subscriptions /scanner/stripe_frames)
depth_subs=$(subscriptions /scanner/depth)
mantis topic echo --once --no-arr /scanner/depth > "$work/echo.txt" 2>&1 &
echo_pid=$!
mantis topic hz /scanner/stripe_frames --duration 15 > "$work/hz.txt" 2>&1 &
hz_pid=$!
wait_for "subscriptions /scanner/depth" "$((depth_subs + 1))" 20 || echo "note: echo subscription not seen"
wait_for "subscriptions /scanner/stripe_frames" "$((frames_subs + 1))" 20 || echo "note: hz subscription not seen"

out=$(mantis service call "$SCAN" mantis_msgs/srv/Scan "{}" 2>&1)
check "the sweep is accepted" '[[ "$out" == *"success: true"* ]]'

for ((i = 0; i < 60; ++i)); do kill -0 $echo_pid 2> /dev/null || break; sleep 1; done
kill -0 $echo_pid 2> /dev/null && kill $echo_pid
wait $echo_pid; echo_rc=$?
out=$(cat "$work/echo.txt")
check "echo --once exits 0 after one message" '[[ $echo_rc -eq 0 ]]'
check "echo --once prints the depth image header" '[[ "$out" == *"encoding: 32FC1"* && "$out" == *"height: 480"* && "$out" == *"width: 640"* && "$out" == *"frame_id: camera_optical_frame"* ]]'
check "echo --once prints exactly one message" '[[ $(grep -c "^---$" "$work/echo.txt") -eq 1 ]]'

wait $hz_pid
out=$(cat "$work/hz.txt")
rate=$(sed -n 's/^average rate: \([0-9.]*\).*/\1/p' "$work/hz.txt" | tail -1)
check "hz reports a rate on /scanner/stripe_frames during the sweep" '[[ -n "$rate" ]] && awk "BEGIN{exit !($rate > 0)}"'

check "the container is still running" 'kill -0 $launch_pid'
if [ $fail -ne 0 ]; then
  echo "--- hz"; cat "$work/hz.txt"; echo "--- echo"; head -40 "$work/echo.txt"
  echo "--- launch log"; tail -40 "$work/launch.log"
fi
exit $fail
