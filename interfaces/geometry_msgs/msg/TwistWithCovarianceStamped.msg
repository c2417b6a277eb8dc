# Velocity with covariance and a header.
std_msgs/Header header
TwistWithCovariance twist
