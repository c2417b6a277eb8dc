# One multi-DOF waypoint; arrays are parallel to joint_names.
geometry_msgs/Transform[] transforms
geometry_msgs/Twist[] velocities
geometry_msgs/Twist[] accelerations
builtin_interfaces/Duration time_from_start  # relative to the trajectory header stamp
