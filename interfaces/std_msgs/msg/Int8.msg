# Wrapper holding one int8 value.
int8 data
