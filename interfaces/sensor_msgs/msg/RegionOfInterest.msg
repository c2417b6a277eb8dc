# Rectangular sub-window of an image.
uint32 x_offset  # leftmost column, pixels
uint32 y_offset  # top row, pixels
uint32 height  # pixels; 0 = full image
uint32 width  # pixels; 0 = full image
bool do_rectify  # true when taken from the rectified image
