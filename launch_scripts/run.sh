#!/usr/bin/env bash
# Set up, build and run the main job on the embedded simulator.
#
# The main job is the desk survey (launch_scripts/demo.sh -> desk_survey.launch.yaml): sim ->
# scanner -> fusion -> detection -> survey report, all components of one container.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/launch_scripts/setup.sh"
set +u; source "$ROOT/install/setup.bash"; set -u
exec "$ROOT/launch_scripts/demo.sh" "$@"
