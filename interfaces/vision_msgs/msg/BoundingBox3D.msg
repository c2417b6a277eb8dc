# 3-D box given by its centre pose and side lengths.
geometry_msgs/Pose center
geometry_msgs/Vector3 size  # extent along the box axes, m
