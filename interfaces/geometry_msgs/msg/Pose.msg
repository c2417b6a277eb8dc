# Position and orientation in 3-D space.
Point position
Quaternion orientation  # unit quaternion
