# Several 2-D boxes sharing one header.
std_msgs/Header header
BoundingBox2D[] boxes
