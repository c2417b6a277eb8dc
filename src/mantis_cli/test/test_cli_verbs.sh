#!/usr/bin/env bash
# The introspection verbs against a peer process (cli_test_publisher): topic list/info/echo/
# hz/pub/type, node list/info, param get/set/describe/dump/load, service list/type/call.
# Loopback only, on a domain derived from this shell's PID; every command is bounded.
set -u
PEER="$1"; BIN="$2"
RATE="${MANTIS_CLI_TEST_RATE:-30}"
export ROS_LOCALHOST_ONLY=1
export ROS_DOMAIN_ID=$(( ($$ % 150) + 50 ))
T="$BIN/mantis-topic"; N="$BIN/mantis-node"; P="$BIN/mantis-param"; S="$BIN/mantis-service"
tmp=$(mktemp -d)
"$PEER" --ros-args -p rate:="$RATE" >"$tmp/peer.log" 2>&1 &
peer=$!
trap 'kill "$peer" 2>/dev/null; wait "$peer" 2>/dev/null; rm -rf "$tmp"' EXIT
for _ in $(seq 50); do grep -q ready "$tmp/peer.log" && break; sleep 0.1; done

fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; echo "--- output:"; echo "$out"; fail=1; fi; }
nl=$'\n'

out=$(timeout 10 "$T" list -t)
check "topic list -t shows topics with types" '[[ "$out" == *"/chatter [std_msgs/msg/String]"* && "$out" == *"/camera/image [sensor_msgs/msg/Image]"* ]]'
out=$(timeout 10 "$T" list)
check "topic list without types" '[[ "$out" == *"/chatter${nl}"* && "$out" != *"[std_msgs"* ]]'
out=$(timeout 10 "$T" info /chatter)
check "topic info counts" '[[ "$out" == *"Type: std_msgs/msg/String"* && "$out" == *"Publisher count: 1"* && "$out" == *"Subscription count: 0"* ]]'
out=$(timeout 10 "$T" info -v /camera/image)
check "topic info -v lists the endpoint" '[[ "$out" == *"Node name: cli_talker"* && "$out" == *"Node namespace: /"* && "$out" == *"Endpoint type: PUBLISHER"* && "$out" == *"GID: "*.*.*.* && "$out" == *"History (Depth): KEEP_LAST (2)"* && "$out" == *"Reliability: RELIABLE"* ]]'
out=$(timeout 10 "$T" info /nope 2>&1); rc=$?
check "topic info on an unknown topic fails" '[[ $rc -ne 0 && "$out" == *"Unknown topic '"'"'/nope'"'"'"* ]]'
out=$(timeout 10 "$T" type /chatter)
check "topic type" '[[ "$out" == "std_msgs/msg/String" ]]'
out=$(timeout 15 "$T" echo --once /chatter)
check "echo --once prints YAML and ---" '[[ "$out" == "data: hello mantis${nl}---" ]]'
out=$(timeout 15 "$T" echo --once /chatter --field data)
check "echo --field data" '[[ "$out" == "hello mantis${nl}---" ]]'
out=$(timeout 15 "$T" echo --once /chatter --field nope 2>&1); rc=$?
check "echo --field with an unknown field names it" '[[ $rc -ne 0 && "$out" == "--field nope: no such field in std_msgs/msg/String" ]]'
out=$(timeout 15 "$T" echo --once /camera/image --no-arr)
check "echo --no-arr on the image" '[[ "$out" == *"width: 1920"* && "$out" == *"encoding: rgb8"* && "$out" == *"data: '"'"'<sequence length: 6220800>'"'"'"* ]]'
out=$(timeout 15 "$T" echo --once /mystery 2>&1); rc=$?
check "echo of an unknown type names it" '[[ $rc -ne 0 && "$out" == *"fake_msgs/msg/Mystery"* ]]'
out=$(timeout 20 "$T" hz /camera/image --window 60 --duration 7)
# The median of the readings over a full 60-message window: one scheduling hiccup of this
# shared machine moves a single reading, not the median.
full=$(awk '/average rate:/ {r = $3} /window: 60$/ {print r}' <<<"$out" | sort -n)
n=$(grep -c . <<<"$full")
median=$(sed -n "$(( (n + 1) / 2 ))p" <<<"$full")
echo "hz of /camera/image (1920x1080 rgb8) at $RATE Hz: median of $n full-window readings ${median:-none}"
check "hz reads the publisher rate within 0.5 Hz" '[[ $n -ge 3 && -n "$median" ]] && awk -v r="$median" -v e="$RATE" "BEGIN{exit !(r > e - 0.5 && r < e + 0.5)}"'
out=$(timeout 10 "$T" bw /camera/image --duration 2.5)
check "bw reports MB/s and the message size" '[[ "$out" == *"MB/s from"* && "$out" == *"Message size mean: 6.22 MB"* ]]'
out=$(timeout 15 "$T" pub --once /cli_in std_msgs/msg/String "{data: ping}")
sleep 0.5
check "pub --once reaches the subscriber" 'grep -q "received: ping" "$tmp/peer.log"'
out=$(timeout 15 "$T" pub -t 3 --rate 20 /cli_in std_msgs/msg/String "{data: thrice}")
sleep 0.5
check "pub -t 3 publishes three messages" '[[ $(grep -c "received: thrice" "$tmp/peer.log") -eq 3 && "$out" == *"publishing #3"* ]]'
out=$(timeout 10 "$T" pub --once /cli_in std_msgs/msg/String "{nosuch: 1}" 2>&1); rc=$?
check "pub with a bad field is refused" '[[ $rc -ne 0 && "$out" == *"nosuch"* ]]'

out=$(timeout 10 "$N" list)
check "node list" '[[ "$out" == "/cli_talker" ]]'
out=$(timeout 10 "$N" info /cli_talker)
check "node info sections" '[[ "$out" == "/cli_talker${nl}  Subscribers:${nl}    /cli_in: std_msgs/msg/String${nl}  Publishers:${nl}"* && "$out" == *"    /chatter: std_msgs/msg/String"* && "$out" == *"  Service Servers:"*"    /cli_talker/enable: std_srvs/srv/SetBool"*"  Service Clients:"* ]]'

out=$(timeout 10 "$P" list /cli_talker)
check "param list" '[[ "$out" == "  gain${nl}  label${nl}  rate${nl}  use_sim_time" ]]'
out=$(timeout 10 "$P" get /cli_talker rate)
check "param get double" '[[ "$out" == "Double value is: $RATE.0" ]]'
out=$(timeout 10 "$P" set /cli_talker gain 7)
check "param set" '[[ "$out" == "Set parameter successful" ]]'
out=$(timeout 10 "$P" get /cli_talker gain)
check "param get after set" '[[ "$out" == "Integer value is: 7" ]]'
out=$(timeout 10 "$P" set /cli_talker gain oops); rc=$?
check "param set of a wrong type is refused" '[[ $rc -ne 0 && "$out" == *"expects type integer"* ]]'
out=$(timeout 10 "$P" describe /cli_talker label)
check "param describe" '[[ "$out" == "Parameter name: label${nl}  Type: string${nl}  Constraints:" ]]'
out=$(timeout 10 "$P" dump /cli_talker)
check "param dump is a ROS 2 parameter file" '[[ "$out" == "/cli_talker:${nl}  ros__parameters:${nl}    gain: 7${nl}    label: '"'"'camera'"'"'${nl}    rate: $RATE.0${nl}    use_sim_time: false" ]]'
printf '/cli_talker:\n  ros__parameters:\n    gain: 11\n    label: lab\n' >"$tmp/p.yaml"
out=$(timeout 10 "$P" load /cli_talker "$tmp/p.yaml")
check "param load" '[[ "$out" == *"Set parameter gain successful"* && "$out" == *"Set parameter label successful"* ]]'
out=$(timeout 10 "$P" get /cli_talker label)
check "param get string after load" '[[ "$out" == "String value is: lab" ]]'

out=$(timeout 10 "$S" list -t)
check "service list -t" '[[ "$out" == *"/cli_talker/enable [std_srvs/srv/SetBool]"* && "$out" == *"/cli_talker/get_parameters [rcl_interfaces/srv/GetParameters]"* ]]'
out=$(timeout 10 "$S" type /cli_talker/enable)
check "service type" '[[ "$out" == "std_srvs/srv/SetBool" ]]'
out=$(timeout 15 "$S" call /cli_talker/enable std_srvs/srv/SetBool "{data: false}")
check "service call SetBool" '[[ "$out" == *"response:${nl}success: true${nl}message: disabled"* ]]'
out=$(timeout 15 "$S" call /cli_talker/get_parameters rcl_interfaces/srv/GetParameters "{names: [gain]}")
check "service call with a sequence request" '[[ "$out" == *"response:"*"integer_value: 11"* ]]'
out=$(timeout 15 "$S" call /nope std_srvs/srv/SetBool "{}" --timeout 1 2>&1); rc=$?
check "service call without a server fails" '[[ $rc -ne 0 && "$out" == *"/nope is not available"* ]]'
exit $fail
