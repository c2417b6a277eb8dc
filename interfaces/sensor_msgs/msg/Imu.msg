# Inertial measurement with covariances (row-major 3x3; element 0 = -1 marks a missing quantity).
std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity  # rad/s
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration  # m/s^2
float64[9] linear_acceleration_covariance
