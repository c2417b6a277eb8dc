# Multi-dimensional float64 array stored flat, with its layout.
MultiArrayLayout layout
float64[] data
