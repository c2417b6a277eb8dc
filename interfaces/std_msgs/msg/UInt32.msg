# Wrapper holding one uint32 value.
uint32 data
