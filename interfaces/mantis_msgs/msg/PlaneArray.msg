# Planes extracted from one frame, with a per-pixel plane label image.
std_msgs/Header header  # stamp and frame of the source data
Plane[] planes
int32 floor_index  # index into planes of the floor; -1 when none
sensor_msgs/Image label_image  # mono16 (16UC1): plane index + 1 per pixel, 0 = no plane
