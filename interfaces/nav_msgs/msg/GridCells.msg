# Set of cells of a regular grid, given by their centres.
std_msgs/Header header
float32 cell_width  # m
float32 cell_height  # m
geometry_msgs/Point[] cells
