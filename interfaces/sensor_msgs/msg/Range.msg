# Single distance reading from a ranger with a cone-shaped field of view.
std_msgs/Header header

# radiation_type values
uint8 ULTRASOUND=0
uint8 INFRARED=1

uint8 radiation_type
float32 field_of_view  # full cone angle, rad
float32 min_range  # m
float32 max_range  # m
float32 range  # m
float32 variance  # m^2; 0 when unknown
