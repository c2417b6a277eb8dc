#!/usr/bin/env bash
# Set up, build and run the main job on the embedded simulator.
#
# The full desk-survey pipeline (sim -> scanner -> fusion -> detection in one container) is
# not built yet. Until it is, this runs the most complete working demo and says which.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/launch_scripts/setup.sh"
set +u; source "$ROOT/install/setup.bash"; set -u
exec "$ROOT/launch_scripts/demo.sh" "$@"
