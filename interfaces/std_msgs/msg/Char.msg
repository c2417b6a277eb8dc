# Wrapper holding one char (an unsigned 8-bit value in ROS 2).
char data
