#!/usr/bin/env bash
# The dispatcher runs mantis-VERB from PATH, lists verbs, and reports unknown verbs clearly.
set -u
MANTIS="$1"; IFACE="$2"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
ln -s "$IFACE" "$tmp/mantis-interface"
printf '#!/bin/sh\necho bench-ran "$@"\n' > "$tmp/mantis-bench-demo"; chmod +x "$tmp/mantis-bench-demo"
export PATH="$tmp:/usr/bin:/bin"
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; else echo "ok: $1"; fi; }
out=$("$MANTIS" --help); check "help lists verbs" '[[ "$out" == *"  interface"* && "$out" == *"  demo"* ]]'
out=$("$MANTIS" interface show sensor_msgs/msg/Image)
check "interface show expands nested types" '[[ "$out" == *"std_msgs/Header header"* && "$out" == *$'"'"'\tbuiltin_interfaces/Time stamp'"'"'* && "$out" == *$'"'"'\t\tint32 sec'"'"'* ]]'
out=$("$MANTIS" interface show composition_interfaces/srv/LoadNode)
check "service show has both parts" '[[ "$out" == *"string package_name"* && "$out" == *"---"* && "$out" == *"uint64 unique_id"* ]]'
out=$("$MANTIS" interface list); check "list has messages and services" '[[ "$out" == *"    sensor_msgs/msg/PointCloud2"* && "$out" == *"    rcl_interfaces/srv/SetParameters"* ]]'
out=$("$MANTIS" bench demo --json); check "bench runs mantis-bench-AREA with args" '[[ "$out" == "bench-ran --json" ]]'
out=$("$MANTIS" nosuchverb 2>&1); rc=$?; check "unknown verb is reported" '[[ $rc -eq 127 && "$out" == *"not a mantis verb"* ]]'
out=$("$MANTIS" interface show sensor_msgs/msg/Nope 2>&1); rc=$?; check "unknown type is reported" '[[ $rc -ne 0 && "$out" == *"Unknown type"* ]]'
exit $fail
