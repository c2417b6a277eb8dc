# Position and rotation in a plane.
Point2D position
float64 theta  # rad
