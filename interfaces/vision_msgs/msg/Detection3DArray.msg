# Detections in one 3-D input.
std_msgs/Header header
Detection3D[] detections
