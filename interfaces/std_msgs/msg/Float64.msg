# Wrapper holding one float64 value.
float64 data
