# Wrapper holding one opaque byte.
byte data
