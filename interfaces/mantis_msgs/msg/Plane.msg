# One planar segment found in a point cloud; coordinates in the frame of the enclosing header.
float64[4] coefficients  # a, b, c, d of a*x + b*y + c*z + d = 0; (a, b, c) unit normal pointing toward the camera; d in m
geometry_msgs/Point centroid  # mean of the inlier points, m
float64 area  # area of the convex hull, m^2
uint32 inlier_count  # number of points assigned to the plane
float64 rms_residual  # RMS point-to-plane distance of the inliers, m
bool is_floor  # true for the plane chosen as the floor
float64 height_above_floor  # centroid height above the floor plane, m; NaN when no floor was found
geometry_msgs/Point[] hull  # convex hull of the inliers projected onto the plane, in order, m
