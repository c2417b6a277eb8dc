#!/bin/bash
# Several hosts on one machine: two network namespaces joined by a veth pair,
# a mantis_rmw_security_peer publisher in one and a subscriber in the other.
#
#   multi_host_test.sh <mantis_rmw_security_peer> <backend>...
#
# Checks, per backend: discovery across the link by multicast (default);
# unicast discovery through MANTIS_DDS_PEERS / ROS_STATIC_PEERS with
# multicast off (ROS_AUTOMATIC_DISCOVERY_RANGE=OFF in the participants, and
# the veths' MULTICAST flag and multicast route removed), and none without peers;
# ROS_DOMAIN_ID separation; ROS_LOCALHOST_ONLY=1 and
# ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST keep traffic on one host; cutting the
# link (ip link set down) and restoring it resumes the flow of a reliable
# keep_last(100) topic with nothing lost that was published during the outage;
# 4 MiB samples at 10 Hz cross the link with none lost.
# Everything is created here with unique names (mantis_t<pid>_a/_b, veth
# mt<pid>a/b, 10.x.y.0/24 chosen from the pid) and removed on exit.
# Needs root and iproute2: exits 77 (skipped) without them.
set -u
PEER=$1; shift
BACKENDS=("$@")
if [ "$(id -u)" != 0 ] || ! command -v ip >/dev/null; then
  echo "SKIP: needs root and iproute2 (ip netns)"; exit 77
fi
NSA=mantis_t$$_a; NSB=mantis_t$$_b; VA=mt$$a; VB=mt$$b
X=$(( 100 + $$ % 100 )); Y=$(( ($$ / 100) % 250 ))
IPA=10.$X.$Y.1; IPB=10.$X.$Y.2
DOMAIN=$(( 1 + $$ % 200 ))
TMP=$(mktemp -d /tmp/mantis_multi_host_XXXXXX)
cleanup() {
  ip netns del "$NSA" 2>/dev/null; ip netns del "$NSB" 2>/dev/null
  rm -rf "$TMP"
}
trap cleanup EXIT INT TERM
ip netns add "$NSA" || { echo "SKIP: cannot create network namespaces"; exit 77; }
ip netns add "$NSB" || exit 1
ip link add "$VA" type veth peer name "$VB" || exit 1
ip link set "$VA" netns "$NSA" && ip link set "$VB" netns "$NSB" || exit 1
ip -n "$NSA" addr add "$IPA/24" dev "$VA" && ip -n "$NSB" addr add "$IPB/24" dev "$VB" || exit 1
for ns in "$NSA" "$NSB"; do ip -n "$ns" link set lo up; done
ip -n "$NSA" link set "$VA" up && ip -n "$NSB" link set "$VB" up || exit 1
multicast() {  # on|off
  if [ "$1" = on ]; then
    ip -n "$NSA" link set "$VA" multicast on; ip -n "$NSB" link set "$VB" multicast on
    ip -n "$NSA" route replace 224.0.0.0/4 dev "$VA"; ip -n "$NSB" route replace 224.0.0.0/4 dev "$VB"
  else
    ip -n "$NSA" route del 224.0.0.0/4 2>/dev/null; ip -n "$NSB" route del 224.0.0.0/4 2>/dev/null
    ip -n "$NSA" link set "$VA" multicast off; ip -n "$NSB" link set "$VB" multicast off
  fi
}
# Separate hosts share no memory: each process gets a private /dev/shm (in
# its own mount namespace), or Fast DDS's shared-memory transport would
# bypass the network between the namespaces.
host() {  # host <netns> <env...> -- runs the peer there
  local ns=$1; shift
  ip netns exec "$ns" unshare -m --propagation private \
    sh -c 'mount -t tmpfs mantis_shm /dev/shm && exec env "$@"' sh "$@"
}
FAILS=0; N=0
# run <name> <expect: none|some|all> <seconds> <pub env> <sub env> [outage]
# Runs a publisher in A and a subscriber in B, on one topic; "all" means the
# subscriber saw every sample from its first to its last ("missing 0").
run() {
  local name=$1 expect=$2 secs=$3 penv=$4 senv=$5 outage=${6:-}
  N=$((N + 1))
  local topic="rt/mantis_multi_host/$$/$N" marker="MH$$N${N}Q"
  host "$NSB" ROS_DOMAIN_ID=$DOMAIN $senv "$PEER" sub env "$topic" "$secs" "$marker" >"$TMP/sub.out" 2>"$TMP/sub.err" &
  local sub=$!
  sleep 0.3
  host "$NSA" ROS_DOMAIN_ID=$DOMAIN $penv "$PEER" pub env "$topic" "$secs" "$marker" >"$TMP/pub.out" 2>"$TMP/pub.err" &
  local pub=$!
  if [ -n "$outage" ]; then
    # Cut once the flow runs (the subscriber's "first sample" line; at most 10 s), so the
    # outage falls inside the observed window.
    local i
    for ((i = 0; i < 100; ++i)); do grep -q "first sample" "$TMP/sub.out" && break; sleep 0.1; done
    sleep 1; ip -n "$NSA" link set "$VA" down
    sleep "$outage"; ip -n "$NSA" link set "$VA" up
    multicast on
  fi
  wait $pub; local prc=$?
  wait $sub; local src=$?
  local line; line=$(grep received "$TMP/sub.out")
  local got; got=$(echo "$line" | awk '{print $2}'); got=${got:-0}
  local missing; missing=$(echo "$line" | awk '{print $8}'); missing=${missing:-0}
  local last; last=$(echo "$line" | awk '{print $6}'); last=${last:--1}
  local ok=1
  [ $prc = 0 ] && [ $src = 0 ] || ok=0
  case $expect in
    none) [ "$got" = 0 ] || ok=0 ;;
    some) [ "$got" -gt 20 ] || ok=0 ;;
    all) [ "$got" -gt 20 ] && [ "$missing" = 0 ] || ok=0 ;;
  esac
  if [ $ok = 1 ]; then echo "ok   $name: $line"; else
    echo "FAIL $name (expected $expect): pub rc=$prc sub rc=$src: $line"
    sed 's/^/    pub: /' "$TMP/pub.err" | head -5; sed 's/^/    sub: /' "$TMP/sub.err" | head -5
    FAILS=$((FAILS + 1))
  fi
  [ -n "$outage" ] && OUTAGE_LAST=$last
  return 0
}
# The same in one namespace (A), for the localhost-only controls.
run_local() {
  local name=$1 expect=$2 penv=$3
  N=$((N + 1))
  local topic="rt/mantis_multi_host/$$/$N" marker="MH$$N${N}Q"
  host "$NSA" ROS_DOMAIN_ID=$DOMAIN $penv "$PEER" sub env "$topic" 4 "$marker" >"$TMP/sub.out" 2>"$TMP/sub.err" &
  local sub=$!
  sleep 0.3
  host "$NSA" ROS_DOMAIN_ID=$DOMAIN $penv "$PEER" pub env "$topic" 4 "$marker" >/dev/null 2>"$TMP/pub.err"
  wait $sub
  local got; got=$(grep received "$TMP/sub.out" | awk '{print $2}')
  if [ "${got:-0}" -gt 20 ]; then echo "ok   $name: received $got"; else
    echo "FAIL $name: received ${got:-0}"; cat "$TMP/sub.err" | head -5; FAILS=$((FAILS + 1)); fi
}
for be in "${BACKENDS[@]}"; do
  B="MANTIS_RMW_IMPLEMENTATION=$be"
  echo "== $be: hosts $NSA ($IPA) and $NSB ($IPB), domain $DOMAIN"
  multicast on
  run "$be multicast discovery across hosts" some 3 "$B" "$B"
  run "$be ROS_DOMAIN_ID separates" none 3 "$B ROS_DOMAIN_ID=$((DOMAIN + 1))" "$B"
  run "$be ROS_LOCALHOST_ONLY=1 stays on the host" none 4 "$B ROS_LOCALHOST_ONLY=1" "$B ROS_LOCALHOST_ONLY=1"
  run "$be ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST stays on the host" none 4 \
    "$B ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" "$B ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST"
  run_local "$be ROS_LOCALHOST_ONLY=1 within one host" some "$B ROS_LOCALHOST_ONLY=1"
  multicast off
  O="$B ROS_AUTOMATIC_DISCOVERY_RANGE=OFF"
  run "$be multicast off, no peers: no discovery" none 3 "$O" "$O"
  run "$be multicast off, MANTIS_DDS_PEERS unicast discovery" some 5 "$O MANTIS_DDS_PEERS=$IPB" "$O MANTIS_DDS_PEERS=$IPA"
  run "$be multicast off, ROS_STATIC_PEERS unicast discovery" some 5 "$O ROS_STATIC_PEERS=$IPB" "$O ROS_STATIC_PEERS=$IPA"
  multicast on
  # 1.5 s outage at 50 Hz = 75 samples, within the keep_last(100) history.
  OUTAGE_LAST=-1
  run "$be link down 1.5 s and up: flow resumes, nothing lost" all 10 "$B" "$B" 1.5
  # The flow resumed: samples written well after the outage arrived.
  if [ "$OUTAGE_LAST" -lt 300 ]; then echo "FAIL $be: flow did not resume after the outage (last $OUTAGE_LAST)"; FAILS=$((FAILS + 1)); fi
  # Large samples across the link: 4 MiB at 10 Hz (reliable, keep_last(100)), nothing lost.
  BIG="MANTIS_TEST_SAMPLE_BYTES=4194304 MANTIS_TEST_PERIOD_MS=100"
    run "$be 4 MiB samples at 10 Hz across hosts, nothing lost" all 5 "$B $BIG" "$B"
  echo "     ($be: 4 MiB samples: $(grep wrote "$TMP/pub.out" | awk '{print $2}') written, $(grep received "$TMP/sub.out" | awk '{print $2}') received in the subscriber's 5 s)"
done
echo "$N checks, $FAILS failed"
[ $FAILS = 0 ]
