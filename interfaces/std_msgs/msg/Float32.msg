# Wrapper holding one float32 value.
float32 data
