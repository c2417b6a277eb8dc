# Wrapper holding one bool value.
bool data
