# Acceleration with a header.
std_msgs/Header header
Accel accel
