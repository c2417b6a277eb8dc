# Several poses sharing one header.
std_msgs/Header header
Pose[] poses
