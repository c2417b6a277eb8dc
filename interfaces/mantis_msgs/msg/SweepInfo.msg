# Description of one laser-line sweep, sent with its frames.
std_msgs/Header header  # start time of the sweep, camera optical frame
uint32 sweep_id
uint32 frame_count  # frames in the sweep
float64 start_angle  # stage angle of the first frame, rad
float64 end_angle  # stage angle of the last frame, rad
sensor_msgs/CameraInfo camera_info  # calibration of the camera used
