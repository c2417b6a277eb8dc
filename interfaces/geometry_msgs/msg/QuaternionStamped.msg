# Quaternion with a header.
std_msgs/Header header
Quaternion quaternion
