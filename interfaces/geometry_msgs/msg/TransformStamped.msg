# Transform of child_frame_id relative to header.frame_id, at header.stamp.
std_msgs/Header header
string child_frame_id  # frame whose pose in the parent frame this gives
Transform transform
