# Mapping from class ids to names, with the reporting threshold.
std_msgs/Header header
VisionClass[] class_map
float32 threshold  # lowest score that is reported
