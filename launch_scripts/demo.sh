#!/usr/bin/env bash
# The most complete demo available today (see README "Status"): message types and the codec.
set -euo pipefail
echo "[run] NOTE: the desk-survey pipeline does not exist yet; running the interfaces demo."
echo "[run] Registered ROS 2 interfaces:"
mantis interface list | head -20
echo "    ..."
echo "[run] sensor_msgs/msg/Image as ros2 interface show prints it:"
mantis interface show sensor_msgs/msg/Image
