# Inventory entry: one object found during a mission, located in the building map.
std_msgs/Header header  # detection time; frame_id is the map frame
string class_id  # detector class name
float64 score  # detector confidence, 0..1
geometry_msgs/Point position  # object centre in the map frame, m
geometry_msgs/Vector3 size  # extent along x, y, z of the map frame, m
string room  # room name from the map
string desk  # desk or surface name within the room; empty when none
uint32 scan_index  # index of the scan that produced the detection
