# 2-D shape drawn over an image.
# type values
int32 CIRCLE=0
int32 LINE_STRIP=1
int32 LINE_LIST=2
int32 POLYGON=3
int32 POINTS=4
# action values
int32 ADD=0
int32 REMOVE=1

std_msgs/Header header
string ns
int32 id
int32 type
int32 action
geometry_msgs/Point position  # pixel coordinates
float32 scale  # shape size, e.g. circle diameter, pixels
std_msgs/ColorRGBA outline_color
uint8 filled  # nonzero to fill the shape
std_msgs/ColorRGBA fill_color
builtin_interfaces/Duration lifetime  # 0 = forever
geometry_msgs/Point[] points
std_msgs/ColorRGBA[] outline_colors  # per point; may be empty
