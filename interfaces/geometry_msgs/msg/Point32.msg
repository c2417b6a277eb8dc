# Position in 3-D space with single-precision coordinates.
float32 x
float32 y
float32 z
