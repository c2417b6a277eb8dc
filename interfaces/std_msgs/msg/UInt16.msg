# Wrapper holding one uint16 value.
uint16 data
