# One sweep of a planar laser range finder.
std_msgs/Header header
float32 angle_min  # first beam angle, rad
float32 angle_max  # last beam angle, rad
float32 angle_increment  # angle between beams, rad
float32 time_increment  # time between beams, s
float32 scan_time  # time between scans, s
float32 range_min  # m
float32 range_max  # m
float32[] ranges  # m; values outside range_min..range_max are invalid
float32[] intensities  # device units; may be empty
