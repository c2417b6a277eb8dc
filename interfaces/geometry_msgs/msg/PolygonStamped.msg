# Polygon with a header.
std_msgs/Header header
Polygon polygon
