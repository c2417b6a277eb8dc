# How a flat data array maps to a multi-dimensional array.
MultiArrayDimension[] dim  # outermost dimension first
uint32 data_offset  # leading elements of data to skip
