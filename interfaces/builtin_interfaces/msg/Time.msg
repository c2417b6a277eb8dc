# Instant as whole seconds plus nanoseconds since the epoch of the source clock.
int32 sec  # seconds
uint32 nanosec  # nanoseconds after sec, 0..999999999
