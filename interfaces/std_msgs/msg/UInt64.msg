# Wrapper holding one uint64 value.
uint64 data
