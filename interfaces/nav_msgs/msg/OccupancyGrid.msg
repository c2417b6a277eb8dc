# 2-D occupancy map stored row-major from the origin cell.
std_msgs/Header header
MapMetaData info
int8[] data  # occupancy probability 0..100, -1 = unknown
