#!/usr/bin/env bash
# Set up, build and run the main job on the embedded simulator.
#
# The main job is the desk survey (launch_scripts/demo.sh -> desk_survey.launch.yaml): sim ->
# scanner -> fusion -> detection -> survey report, all components of one container.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Build only what the survey needs, without tests (test.sh builds everything with tests).
export MANTIS_BUILD_ARGS="${MANTIS_BUILD_ARGS:---packages-up-to mantis_inventory mantis_detection mantis_bag mantis_cli mantis_container mantis_system_tests}"
export MANTIS_CMAKE_ARGS="${MANTIS_CMAKE_ARGS:--DBUILD_TESTING=OFF}"
"$ROOT/launch_scripts/setup.sh"
set +u; source "$ROOT/install/setup.bash"; set -u
exec "$ROOT/launch_scripts/demo.sh" "$@"
