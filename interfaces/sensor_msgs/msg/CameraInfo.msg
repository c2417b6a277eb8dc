# Pinhole camera calibration: image size, distortion, intrinsics, rectification, projection.
std_msgs/Header header
uint32 height  # pixels, of the calibrated image
uint32 width  # pixels, of the calibrated image
string distortion_model  # e.g. plumb_bob, rational_polynomial, equidistant
float64[] d  # distortion coefficients; count depends on the model
float64[9] k  # intrinsic matrix, 3x3 row-major
float64[9] r  # rectification rotation, 3x3 row-major
float64[12] p  # projection matrix, 3x4 row-major
uint32 binning_x  # horizontal binning; 0 or 1 means none
uint32 binning_y  # vertical binning; 0 or 1 means none
RegionOfInterest roi  # sub-window of the full image; all zeros means the full image
