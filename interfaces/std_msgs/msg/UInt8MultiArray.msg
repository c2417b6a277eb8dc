# Multi-dimensional uint8 array stored flat, with its layout.
MultiArrayLayout layout
uint8[] data
