# Point in a plane, e.g. image coordinates.
float64 x
float64 y
