# Size, resolution and placement of an occupancy grid.
builtin_interfaces/Time map_load_time  # when the map was loaded
float32 resolution  # m per cell
uint32 width  # cells
uint32 height  # cells
geometry_msgs/Pose origin  # pose of cell (0,0) in the map frame
