# Position and heading in a plane.
float64 x
float64 y
float64 theta  # rad
