# Colour with opacity; each channel nominally in 0..1.
float32 r
float32 g
float32 b
float32 a  # opacity, 0 transparent .. 1 opaque
