# Position in 3-D space.
float64 x
float64 y
float64 z
