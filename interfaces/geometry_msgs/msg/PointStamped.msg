# Point with a header.
std_msgs/Header header
Point point
