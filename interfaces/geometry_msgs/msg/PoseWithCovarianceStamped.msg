# Pose with covariance and a header.
std_msgs/Header header
PoseWithCovariance pose
