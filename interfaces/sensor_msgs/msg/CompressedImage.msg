# Image in a compressed file format.
std_msgs/Header header
string format  # e.g. jpeg or png
uint8[] data  # compressed bytes
