# Wrapper holding one int16 value.
int16 data
