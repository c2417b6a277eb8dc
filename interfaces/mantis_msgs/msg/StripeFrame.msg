# One camera frame of a laser-line sweep.
std_msgs/Header header  # capture time, camera optical frame
sensor_msgs/Image image
uint32 sweep_id  # sweep this frame belongs to
uint32 frame_index  # position within the sweep, 0-based
uint32 frame_count  # total frames in the sweep
float64 stage_angle  # stage angle reported by the encoder, rad
int64 encoder_ticks  # raw encoder count at capture
bool laser_on  # false for the ambient (background) frame
