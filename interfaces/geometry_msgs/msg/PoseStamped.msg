# Pose with a header.
std_msgs/Header header
Pose pose
