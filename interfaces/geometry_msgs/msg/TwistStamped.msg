# Velocity with a header.
std_msgs/Header header
Twist twist
