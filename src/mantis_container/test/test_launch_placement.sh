#!/usr/bin/env bash
# One launch file, two placements: with the listener composed next to the talker, the 4 MB
# images arrive as the published objects; with the launch argument that moves the listener
# into a second container process, they arrive over DDS as intact copies.
set -u
LAUNCH="$1"; CONTAINER="$2"; PREFIX="$3"; FILE="$4"
# A prefix where `pkg: mantis_container, exec: mantis_container` is this build's container.
stage=$(mktemp -d); trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/share/mantis_container" "$stage/lib/mantis_container"
ln -s "$CONTAINER" "$stage/lib/mantis_container/mantis_container"
export MANTIS_PREFIX_PATH="$stage:$PREFIX"
export ROS_DOMAIN_ID=$(( 100 + $$ % 50 ))
export ROS_LOCALHOST_ONLY=1
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }

run() {  # run the launch for a few seconds, then SIGINT; prints its output
  local out="$stage/out.txt"
  "$LAUNCH" "$FILE" "$@" > "$out" 2>&1 &
  local pid=$!
  for _ in $(seq 1 100); do
    grep -q "image 3:" "$out" && break
    sleep 0.1
  done
  kill -INT $pid; wait $pid; echo "exit=$?" >> "$out"
  cat "$out"
}

out=$(run)
echo "--- composed:"; echo "$out"
check "composed: images are the published objects" \
  '[[ $(grep -c "same object as published (zero-copy), content intact" <<<"$out") -eq 3 ]]'
check "composed: the listener runs in container first" '[[ "$out" == *"[first"*"image 1"* ]]'
check "composed: clean exit" '[[ "$out" == *"exit=0"* ]]'

out=$(run listener_container:=/second)
echo "--- two processes:"; echo "$out"
check "two processes: images are intact 4 MB copies over DDS" \
  '[[ $(grep -c "4194304 bytes, a copy received over DDS, content intact" <<<"$out") -eq 3 ]]'
check "two processes: the listener runs in container second" '[[ "$out" == *"[second"*"image 1"* ]]'
check "two processes: clean exit" '[[ "$out" == *"exit=0"* ]]'
exit $fail
