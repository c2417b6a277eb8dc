# 2-D box given by its centre pose and side lengths.
Pose2D center
float64 size_x  # same units as center, usually pixels
float64 size_y  # same units as center, usually pixels
