# Wrapper holding one string value.
string data
