# Wrapper holding one int32 value.
int32 data
