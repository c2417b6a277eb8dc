# Uncompressed 2-D image.
std_msgs/Header header
uint32 height  # rows, pixels
uint32 width  # columns, pixels
string encoding  # pixel format, e.g. rgb8, mono16, 32FC1
uint8 is_bigendian  # nonzero when multi-byte samples are big-endian
uint32 step  # bytes per row
uint8[] data  # step * height bytes
