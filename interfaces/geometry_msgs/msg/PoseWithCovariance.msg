# Pose with its 6x6 uncertainty.
Pose pose
float64[36] covariance  # row-major 6x6 over x, y, z, rotation about x, y, z
