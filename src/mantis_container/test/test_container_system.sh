#!/usr/bin/env bash
# The container as a separate process: components loaded, listed and unloaded from another
# process through the ROS 2 composition services (mantis component), a failing load that
# leaves the container running, and a clean exit on SIGINT.
set -u
CONTAINER="$1"; COMPONENT="$2"; PREFIX="$3"
export MANTIS_PREFIX_PATH="$PREFIX"
export ROS_DOMAIN_ID=$(( 150 + $$ % 80 ))
export ROS_LOCALHOST_ONLY=1
log=$(mktemp); trap 'kill $pid 2>/dev/null; rm -f "$log"' EXIT
"$CONTAINER" --ros-args -r __node:=test_container > "$log" 2>&1 &
pid=$!
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }

out=$("$COMPONENT" load /test_container mantis_container_test mantis_container_test::Listener -n ears 2>&1)
check "load prints the ros2 component line" '[[ "$out" == "Loaded component 1 into '"'"'/test_container'"'"' container node as '"'"'/ears'"'"'" ]]'
out=$("$COMPONENT" load /test_container mantis_container_test mantis_container_test::Throwing 2>&1); rc=$?
check "a throwing constructor fails with library and class" '[[ $rc -ne 0 && "$out" == *"constructor of '"'"'mantis_container_test::Throwing'"'"'"* && "$out" == *"libmantis_container_test_components.so"* ]]'
out=$("$COMPONENT" load /test_container mantis_container_test mantis_container_test::Talker -n mouth -p period_ms:=100 -p size:=1024 2>&1)
check "second component loads after the failure" '[[ "$out" == *"as '"'"'/mouth'"'"'"* ]]'
out=$("$COMPONENT" list 2>&1)
check "list shows the container and both components" '[[ "$out" == *"/test_container"* && "$out" == *"1  /ears"* && "$out" == *"2  /mouth"* ]]'
out=$("$COMPONENT" unload /test_container 1 2>&1)
check "unload by id" '[[ "$out" == "Unloaded component 1 from '"'"'/test_container'"'"' container node" ]]'
out=$("$COMPONENT" unload /test_container 1 2>&1); rc=$?
check "unloading twice is an error" '[[ $rc -ne 0 && "$out" == *"no component with unique id 1"* ]]'
out=$("$COMPONENT" list /test_container 2>&1)
check "list after unload" '[[ "$out" != *"/ears"* && "$out" == *"/mouth"* ]]'
check "container still running" 'kill -0 $pid'
kill -INT $pid; wait $pid; rc=$?
check "container exits cleanly on SIGINT" '[[ $rc -eq 0 ]]'
[ $fail -eq 0 ] || cat "$log"
exit $fail
