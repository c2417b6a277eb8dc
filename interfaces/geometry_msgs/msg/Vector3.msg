# Free vector in 3-D space (a direction or rate, not a position).
float64 x
float64 y
float64 z
