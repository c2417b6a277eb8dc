# Wrapper holding one int64 value.
int64 data
