# Vector with a header.
std_msgs/Header header
Vector3 vector
