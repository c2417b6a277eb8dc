# Wrapper holding one uint8 value.
uint8 data
