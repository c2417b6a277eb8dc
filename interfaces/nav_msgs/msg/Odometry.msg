# Pose estimate in header.frame_id and velocity in child_frame_id.
std_msgs/Header header
string child_frame_id  # frame of the twist
geometry_msgs/PoseWithCovariance pose
geometry_msgs/TwistWithCovariance twist
