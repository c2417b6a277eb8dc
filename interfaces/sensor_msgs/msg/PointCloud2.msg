# Point cloud as a packed binary buffer described by its fields.
std_msgs/Header header
uint32 height  # rows; 1 for an unorganised cloud
uint32 width  # points per row
PointField[] fields  # layout of one point
bool is_bigendian
uint32 point_step  # bytes per point
uint32 row_step  # bytes per row
uint8[] data  # row_step * height bytes
bool is_dense  # true when every point is valid
