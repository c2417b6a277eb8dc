# Multi-dimensional float32 array stored flat, with its layout.
MultiArrayLayout layout
float32[] data
