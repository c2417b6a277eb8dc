# Several 3-D boxes sharing one header.
std_msgs/Header header
BoundingBox3D[] boxes
