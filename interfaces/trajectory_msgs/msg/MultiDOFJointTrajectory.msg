# Time-parametrised trajectory for multi-DOF joints.
std_msgs/Header header
string[] joint_names
MultiDOFJointTrajectoryPoint[] points
