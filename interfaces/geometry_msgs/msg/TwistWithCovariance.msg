# Velocity with its 6x6 uncertainty.
Twist twist
float64[36] covariance  # row-major 6x6 over vx, vy, vz, wx, wy, wz
