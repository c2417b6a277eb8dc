# Wrench with a header.
std_msgs/Header header
Wrench wrench
