# Time-parametrised trajectory for a set of joints.
std_msgs/Header header
string[] joint_names
JointTrajectoryPoint[] points
