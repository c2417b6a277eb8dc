# Mesh file carried inline.
string filename  # name with extension, which gives the format
uint8[] data  # file contents
