#!/usr/bin/env bash
# Set up a fresh Debian 12 machine for Mantis and build the workspace.
# Idempotent: installs only what is missing, then runs an incremental colcon build.
#
#   ./launch_scripts/setup.sh            install dependencies + build
#   MANTIS_SKIP_BUILD=1 ./launch_scripts/setup.sh   dependencies only
#   MANTIS_BUILD_ARGS="--packages-up-to mantis_fusion" ./launch_scripts/setup.sh
#   MANTIS_CMAKE_ARGS="-DBUILD_TESTING=OFF" ./launch_scripts/setup.sh   (no tests; run.sh does this)
# BUILD_TESTING is always passed explicitly (default ON) because CMake caches it: a build
# without tests followed by one with them must still build the tests.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

# Every Debian package the workspace uses, in one list.
APT_PACKAGES=(
  build-essential cmake ccache pkg-config git python3 python3-yaml
  colcon python3-colcon-core python3-colcon-cmake python3-colcon-test-result
  python3-colcon-package-selection python3-colcon-parallel-executor python3-colcon-output
  python3-colcon-defaults python3-colcon-metadata python3-colcon-library-path
  python3-colcon-bash python3-colcon-recursive-crawl python3-colcon-package-information
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  libeigen3-dev libopencv-dev libopencv-contrib-dev libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev
  libzstd-dev liblz4-dev
  cyclonedds-dev cyclonedds-tools libfastrtps-dev libfastcdr-dev
  libembree-dev libpcl-dev libceres-dev libompl-dev libfcl-dev liboctomap-dev
  liborocos-kdl-dev liburdfdom-dev liburdfdom-headers-dev
  iproute2 openssl libssl-dev libtinyxml2-dev valgrind heaptrack
)

missing=()
for p in "${APT_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ! command -v node >/dev/null 2>&1; then missing+=(nodejs); fi
if ! command -v npm >/dev/null 2>&1; then missing+=(npm); fi

if [ ${#missing[@]} -gt 0 ]; then
  echo "[setup] installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "[setup] Debian packages: all present"
fi

# npm packages for the conformance tests (independent ROS 2 / MCAP readers), local folder.
JS_DIR="$ROOT/tests/js"
if [ -f "$JS_DIR/package.json" ]; then
  if [ ! -d "$JS_DIR/node_modules" ] || [ "$JS_DIR/package.json" -nt "$JS_DIR/node_modules/.mantis-stamp" ]; then
    echo "[setup] installing npm packages into tests/js/node_modules"
    (cd "$JS_DIR" && npm install --no-audit --no-fund --loglevel=error && touch node_modules/.mantis-stamp)
  else
    echo "[setup] npm packages: present"
  fi
fi

if [ "${MANTIS_SKIP_BUILD:-0}" = 1 ]; then exit 0; fi

echo "[setup] colcon build"
# shellcheck disable=SC2086
colcon build --merge-install --symlink-install \
  --event-handlers console_cohesion- console_direct- console_stderr+ \
  ${MANTIS_BUILD_ARGS:-} \
  --cmake-args -DCMAKE_BUILD_TYPE=Release ${MANTIS_CMAKE_ARGS:--DBUILD_TESTING=ON}
echo "[setup] build done: source $ROOT/install/setup.bash"
