#!/usr/bin/env bash
# The desk survey on two "hosts": two network namespaces joined by a veth pair, one
# `mantis launch` in each (each in its own mount namespace with a private /dev/shm, so the
# only path between them is the link), DDS discovery by multicast across the link.
#   host A (mantis_s<pid>_a): desk_survey_container (simulator, scanner, fusion, recorder, survey)
#   host B (mantis_s<pid>_b): detector_container with the detector
# Both run the one launch file with detector_container:=/detector_container; its host
# argument picks each machine's part (host:=perception on A, host:=detector on B).
#   1. reference: the whole survey in one container (host A alone);
#   2. split: host B's detector receives the camera image and fusion depth across the link and
#      the survey gives the same detections (class, probability, box, outcome, map position,
#      per scan, main detector and baseline) as the reference;
#   3. split with the link cut (ip link set down) during the second scan, from the robot
#      reaching the scan pose until 2 s after the scanner has published that scan, then
#      restored: the reliable writers' histories deliver the scan to host B, nothing is
#      restarted or retried and the survey finishes with the same detections.
# Prints the survey wall times and the time from restoring the link to host B's detector
# starting on the scan (figures, not checked).
#   test_desk_survey_split_hosts.sh LAUNCH MODELS_DIR [LAUNCH_ARGS...]
# LAUNCH_ARGS (name:=value) go to every run (short sweeps, a fixed MRF iteration count).
# Needs root and iproute2 (exit 77 = skipped otherwise, and without trained models). Touches
# only the namespaces, veth and addresses (10.x.y.0/24 from the pid) it creates, removed on exit.
set -u
LAUNCH="$1"; MODELS="${MANTIS_TEST_MODELS_DIR:-$2}"; shift 2; ARGS=("$@")
command -v mantis > /dev/null || { echo "FAIL: 'mantis' is not on PATH (source install/setup.bash)"; exit 1; }
if [ "$(id -u)" != 0 ] || ! command -v ip > /dev/null || ! command -v unshare > /dev/null; then
  echo "SKIP: needs root, iproute2 (ip netns) and unshare"; exit 77
fi
if [ ! -f "$MODELS/manifest.yaml" ]; then
  echo "SKIP: no trained detector models ($MODELS/manifest.yaml)"; exit 77
fi
NSA=mantis_s$$_a; NSB=mantis_s$$_b; VA=ms$$a; VB=ms$$b
X=$(( 100 + $$ % 100 )); Y=$(( 100 + ($$ / 100) % 150 ))
IPA=10.$X.$Y.1; IPB=10.$X.$Y.2
export ROS_DOMAIN_ID=$(( 160 + $$ % 60 ))
unset ROS_LOCALHOST_ONLY ROS_AUTOMATIC_DISCOVERY_RANGE ROS_STATIC_PEERS MANTIS_DDS_PEERS
work=$(mktemp -d /tmp/mantis_split_hosts_XXXXXX)
pids=()
cleanup() {
  local p
  for p in "${pids[@]}"; do kill -INT "$p" 2> /dev/null; done
  for p in "${pids[@]}"; do wait "$p" 2> /dev/null; done
  ip netns del "$NSA" 2> /dev/null; ip netns del "$NSB" 2> /dev/null
  rm -rf "$work"
}
trap cleanup EXIT INT TERM
ip netns add "$NSA" || { echo "SKIP: cannot create network namespaces"; exit 77; }
ip netns add "$NSB" || exit 1
ip link add "$VA" type veth peer name "$VB" || exit 1
ip link set "$VA" netns "$NSA" && ip link set "$VB" netns "$NSB" || exit 1
ip -n "$NSA" addr add "$IPA/24" dev "$VA" && ip -n "$NSB" addr add "$IPB/24" dev "$VB" || exit 1
for ns in "$NSA" "$NSB"; do ip -n "$ns" link set lo up; done
link_up() {  # brings both ends up with the multicast route (a link going down drops it)
  ip -n "$NSA" link set "$VA" up && ip -n "$NSB" link set "$VB" up || return 1
  ip -n "$NSA" route replace 224.0.0.0/4 dev "$VA" && ip -n "$NSB" route replace 224.0.0.0/4 dev "$VB"
}
link_up || exit 1
# host NS CMD...: runs CMD on that host, with its own /dev/shm. Replaces the calling shell
# (every step execs), so call it in a subshell: `(host ...)`, or `host ... &`, whose $! is
# then CMD's own pid (for kill -INT).
host() {
  local ns=$1; shift
  exec ip netns exec "$ns" unshare -m --propagation private \
    sh -c 'mount -t tmpfs mantis_shm /dev/shm && exec "$@"' sh "$@"
}
SPLIT="detector_container:=/detector_container"

fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
now() { date +%s.%N; }
calc() { awk "BEGIN { print ($1) }"; }  # calc EXPR: floating-point arithmetic and comparisons
# Waits (at most $3 s, polling every 0.1 s) for a line matching the regex $2 in file $1.
wait_line() {
  local i
  for ((i = 0; i < $3 * 10; ++i)); do
    grep -Eq "$2" "$1" 2> /dev/null && return 0
    sleep 0.1
  done
  return 1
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
survey_done='process\[desk_survey_container-[0-9]*\]: finished cleanly'

# ---- 1. reference: one container, on host A
t0=$(now)
(host "$NSA" mantis launch "$LAUNCH" "${ARGS[@]}" output_dir:="$work/one" models_dir:="$MODELS") \
  > "$work/one.log" 2>&1
rc=$?
t_one=$(calc "$(now) - $t0")
check "one container: the survey finishes with status 0" '[[ $rc -eq 0 ]]'
[ -f "$work/one/report.json" ] || { echo "FAIL: no reference report"; tail -40 "$work/one.log"; exit 1; }
one=$(detections "$work/one/report.json")
scans=$(echo "$one" | wc -l)
check "one container: every scan done" '[[ $scans -ge 2 && $(echo "$one" | grep -c "\"ok\": true") -eq $scans ]]'
check "one container: something detected (the comparison is not vacuous)" '[[ "$one" == *"\"class\": "* ]]'

# Runs the survey split over the two hosts; $1 = run name, $2 = "cut" to cut the link during
# the second scan: from just after the robot reached the scan pose until 2 s after the
# scanner published that scan, so the camera image and depth (and normally fusion's depth
# and planes) the detector needs are written while host B is unreachable. Sets t_run (wall seconds of
# host A's launch), t_outage and t_recover (link up -> host B's detector starts on the scan).
split_run() {
  local name=$1 cut=${2:-}
  host "$NSB" mantis launch "$LAUNCH" host:=detector "${ARGS[@]}" "$SPLIT" models_dir:="$MODELS" \
    > "$work/$name.b.log" 2>&1 &
  local b=$!; pids+=("$b")
  if ! wait_line "$work/$name.b.log" '\[detector_container\].*loaded mantis_detection::DetectorNode' 60; then
    check "$name: the detector loads on host B" 'false'; tail -20 "$work/$name.b.log"; return 1
  fi
  # On host B, before anything of A exists: the camera image must come across the link.
  (host "$NSB" timeout 120 mantis topic --spin-time 60 echo --once --no-arr /camera/image_raw) \
    > "$work/$name.image.txt" 2>&1 &
  local probe=$!
  local t0; t0=$(now)
  host "$NSA" mantis launch "$LAUNCH" host:=perception "${ARGS[@]}" "$SPLIT" output_dir:="$work/$name" \
    models_dir:="$MODELS" > "$work/$name.a.log" 2>&1 &
  local a=$!; pids+=("$a")
  t_recover=""; t_outage=""; published_in_outage=0
  if [ "$cut" = cut ]; then
    if wait_line "$work/$name.a.log" 'scan 2/[0-9]+: ' 180; then
      ip -n "$NSA" link set "$VA" down
      local t_down; t_down=$(now)
      # Down until the scanner has published scan 2 (camera image and depth: its "sweep 2:"
      # line), then 2 s more for fusion's depth and planes (0.5-1 s); at most 12 s in all,
      # within the 20 s participant lease (a longer cut drops the remote participants, and the
      # survey retries the scan instead).
      if wait_line "$work/$name.a.log" 'scanner_driver\]: sweep 2: ' 10; then published_in_outage=1; fi
      sleep 2
      link_up
      local t_up; t_up=$(now)
      t_outage=$(calc "$t_up - $t_down")
      if wait_line "$work/$name.b.log" 'scene 2: ' 120; then
        # "[detector_container] [info] [EPOCH] [detector_node]: scene 2: N detection(s) by D in S s"
        local line; line=$(grep -m1 'scene 2: ' "$work/$name.b.log")
        local ts; ts=$(echo "$line" | sed -n 's/^[^[]*\[[^]]*\] \[[^]]*\] \[\([0-9.]*\)\].*/\1/p')
        local dur; dur=$(echo "$line" | sed -n 's/.* in \([0-9.]*\) s$/\1/p')
        [ -n "$ts" ] && [ -n "$dur" ] && t_recover=$(calc "$ts - $dur - $t_up")
      fi
    else
      check "$name: the second scan starts" 'false'
    fi
  fi
  wait "$a"; local rc=$?
  t_run=$(calc "$(now) - $t0")
  pids=("$b")
  if [ "$cut" = cut ]; then
    check "$name: the scanner published scan 2 while the link was down" '[[ $published_in_outage -eq 1 ]]'
    check "$name: no scan was retried (the cut stayed within the participant lease)" '! grep -q retrying "$work/$name.a.log"'
    check "$name: host B's detector got scan 2 after the link came back" '[[ -n "$t_recover" && $(calc "$t_recover > 0") -eq 1 ]]'
  fi
  check "$name: host A's survey finishes with status 0" '[[ $rc -eq 0 ]]'
  wait "$probe"
  check "$name: host B received /camera/image_raw (640x480 rgb8) across the link" \
    'grep -q "width: 640" "$work/$name.image.txt" && grep -q "height: 480" "$work/$name.image.txt"'
  check "$name: the detector ran on host B" 'grep -q "\[detector_container\].*loaded mantis_detection::DetectorNode" "$work/$name.b.log"'
  check "$name: host A ran no detector" '! grep -q "DetectorNode" "$work/$name.a.log"'
  kill -INT "$b"; wait "$b"; local brc=$?; pids=()
  check "$name: host B stops cleanly" '[[ $brc -eq 0 ]]'
  if [ -f "$work/$name/report.json" ]; then
    local got; got=$(detections "$work/$name/report.json")
    check "$name: the same detections as one container" '[[ "$got" == "$one" ]]'
    [[ "$got" == "$one" ]] || diff <(echo "$one") <(echo "$got")
  else
    check "$name: report.json written" 'false'
  fi
}

# ---- 2. split over two hosts
split_run split
t_split=$t_run
# ---- 3. split, the link cut during the second scan
split_run split_cut cut
t_cut=$t_run
retried=$(grep -c "retrying" "$work/split_cut.a.log")

printf 'survey wall time [s]: one container %.1f, split %.1f, split with the link cut %.1f\n' \
  "$t_one" "$t_split" "$t_cut"
[ -n "$t_recover" ] && printf 'link down %.2f s; link up -> detector on host B starts scan 2: %.3f s (scan retries: %s)\n' \
  "$t_outage" "$t_recover" "$retried"
grep -h "per scan" "$work/one.log" "$work/split.a.log" | sed 's/^/  /'
if [ $fail -ne 0 ]; then
  for f in one split.a split.b split_cut.a split_cut.b; do echo "--- $f.log"; tail -25 "$work/$f.log"; done
fi
exit $fail
