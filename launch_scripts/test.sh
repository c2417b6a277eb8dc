#!/usr/bin/env bash
# Set up, build and run every test of the workspace.
# Prints ctest's summary lines per package and a final "N passed, N failed" line;
# exits non-zero on any failure.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
start=$(date +%s)
"$ROOT/launch_scripts/setup.sh" || { echo "[test] setup/build failed"; echo "0 passed, 1 failed"; exit 1; }
build_done=$(date +%s)

# shellcheck disable=SC1091
set +u; source "$ROOT/install/setup.bash"; set -u
colcon test --merge-install --event-handlers console_cohesion+ \
  --ctest-args --output-on-failure ${MANTIS_TEST_ARGS:-} > "$ROOT/log/test_output.txt" 2>&1
colcon_rc=$?
grep -E "tests passed|Test +#|\*\*\*Failed|Failed  |Timeout|Not Run|Exception|SKIPPED" "$ROOT/log/test_output.txt" | grep -vE "Passed +[0-9.]+ sec$" || true
echo
echo "[test] per-package summary:"
grep -E "^[0-9]+% tests passed" -B0 "$ROOT/log/test_output.txt" || true

passed=0; failed=0
while read -r line; do
  p=$(sed -E 's/.* ([0-9]+) tests?, ([0-9]+) errors?, ([0-9]+) failures?, ([0-9]+) skipped.*/\1 \2 \3 \4/' <<<"$line")
  read -r total errs fails skipped <<<"$p"
  passed=$((passed + total - errs - fails - skipped)); failed=$((failed + errs + fails))
done < <(colcon test-result --test-result-base build 2>/dev/null | grep -E "^build/.*: [0-9]+ tests" || true)
summary=$(colcon test-result --test-result-base build 2>/dev/null | tail -1)
echo "[test] $summary"
colcon test-result --test-result-base build --verbose 2>/dev/null | grep -vE "^Summary" | head -80 || true
end=$(date +%s)
echo "[test] build $((build_done - start)) s, tests $((end - build_done)) s"
total=$(sed -nE 's/^Summary: ([0-9]+) tests, ([0-9]+) errors, ([0-9]+) failures, ([0-9]+) skipped$/\1 \2 \3 \4/p' <<<"$summary")
if [ -n "$total" ]; then
  read -r t e f s <<<"$total"
  passed=$((t - e - f - s)); failed=$((e + f))
  if [ "$colcon_rc" -ne 0 ] && [ "$failed" -eq 0 ]; then failed=1; fi
  echo "$passed passed, $failed failed, $s skipped"
else
  echo "0 passed, 1 failed"
  exit 1
fi
[ "$failed" -eq 0 ] && [ "$colcon_rc" -eq 0 ]
