# Signed time span of sec + nanosec * 1e-9 seconds.
int32 sec  # seconds, may be negative
uint32 nanosec  # nanoseconds added to sec, 0..999999999
