#!/usr/bin/env bash
# DDS Security across vendors at the level of ROS 2 services: a component container secured on
# one middleware (Cyclone DDS or Fast DDS) and the `mantis` verbs secured on the other, on a
# keystore made with `mantis security`. Per direction (server Fast DDS / client Cyclone and
# server Cyclone / client Fast DDS):
#   - `mantis component list` finds the other vendor's container in the graph and calls its
#     list_nodes service;
#   - `mantis component load` of a plugin that does not exist gets the container's error reply;
#   - an unsecured client finds no service of the secured container.
# The Cyclone side always holds the enclave that begins the authentication handshake (`mantis
# security handshake-order`): Debian's Fast DDS 2.9 cannot begin one with Cyclone 0.10 (see
# src/mantis_rmw/SECURITY.md, "Known limits"). Exits 77 (skipped) without the Fast DDS plugin.
set -u
command -v mantis > /dev/null || { echo "FAIL: 'mantis' is not on PATH (source install/setup.bash)"; exit 1; }
lib_dir="$(dirname "$(command -v mantis)")/../lib"
if [ ! -e "$lib_dir/libmantis_rmw_fastdds.so" ]; then
  echo "SKIP: no Fast DDS plugin ($lib_dir/libmantis_rmw_fastdds.so)"; exit 77
fi
export ROS_DOMAIN_ID=$(( 100 + $$ % 40 ))
export ROS_LOCALHOST_ONLY=1
unset MANTIS_SECURITY_ENABLE ROS_SECURITY_ENABLE MANTIS_SECURITY_ENCLAVE_OVERRIDE ROS_SECURITY_ENCLAVE_OVERRIDE
work=$(mktemp -d /tmp/mantis_secure_xv_XXXXXX)
container=""
cleanup() {
  [ -n "$container" ] && kill -INT "$container" 2> /dev/null && wait "$container"
  rm -rf "$work"
}
trap cleanup EXIT INT TERM
fail=0
out=""
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; echo "$out" | sed 's/^/    got: /' | head -5; fail=1; fi; }

KS="$work/keystore"
mantis security create-keystore "$KS" > /dev/null 2>&1 || { echo "FAIL: create-keystore"; exit 1; }
for e in /xv_one /xv_two; do
  mantis security create-enclave "$KS" "$e" > /dev/null || { echo "FAIL: create-enclave $e"; exit 1; }
done
first=$(mantis security handshake-order "$KS" /xv_one /xv_two)
check "handshake-order names one of the two enclaves" '[[ "$first" == /xv_one || "$first" == /xv_two ]]'
if [ "$first" = /xv_one ]; then second=/xv_two; else second=/xv_one; fi
secured() {  # secured BACKEND ENCLAVE CMD...: execs CMD, so call it in a subshell or with &
  local be=$1 enclave=$2; shift 2
  exec env MANTIS_RMW_IMPLEMENTATION="$be" MANTIS_SECURITY_ENABLE=true MANTIS_SECURITY_KEYSTORE="$KS" \
    MANTIS_SECURITY_STRATEGY=Enforce MANTIS_SECURITY_ENCLAVE_OVERRIDE="$enclave" "$@"
}
enclave_of() { if [ "$1" = cyclonedds ]; then echo "$first"; else echo "$second"; fi; }

for pair in "fastdds cyclonedds" "cyclonedds fastdds"; do
  set -- $pair; server=$1; client=$2
  name="/xv_${server}_$$"
  secured "$server" "$(enclave_of "$server")" mantis_container --ros-args -r __node:="${name#/}" \
    > "$work/$server.log" 2>&1 &
  container=$!
  out=$(secured "$client" "$(enclave_of "$client")" timeout 60 mantis component list "$name" 2>&1); rc=$?
  check "$server server, $client client: component list (list_nodes service)" '[[ $rc -eq 0 && "$out" == *"$name"* ]]'
  out=$(secured "$client" "$(enclave_of "$client")" timeout 60 \
    mantis component load "$name" mantis_container mantis_container::NoSuchPlugin 2>&1); rc=$?
  check "$server server, $client client: load_node answers with the container's error" \
    '[[ $rc -ne 0 && "$out" == *"Failed to load component"*"NoSuchPlugin"* ]]'
  out=$(MANTIS_RMW_IMPLEMENTATION="$client" timeout 60 mantis component list "$name" 2>&1); rc=$?
  check "$server server: an unsecured $client client finds no service" '[[ $rc -ne 0 && "$out" == *"not available"* ]]'
  kill -INT "$container"; wait "$container"; rc=$?; container=""
  check "$server server: the secured container stops cleanly" '[[ $rc -eq 0 ]]'
  [ $fail -ne 0 ] && tail -20 "$work/$server.log"
done
exit $fail
