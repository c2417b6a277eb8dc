# Older point cloud form: float32 points plus named per-point channels.
std_msgs/Header header
geometry_msgs/Point32[] points
ChannelFloat32[] channels
