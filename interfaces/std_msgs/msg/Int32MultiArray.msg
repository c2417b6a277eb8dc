# Multi-dimensional int32 array stored flat, with its layout.
MultiArrayLayout layout
int32[] data
