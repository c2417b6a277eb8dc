# Mass, centre of mass and inertia tensor of a rigid body.
float64 m  # mass, kg
Vector3 com  # centre of mass, m
float64 ixx  # kg*m^2 (all six tensor terms)
float64 ixy
float64 ixz
float64 iyy
float64 iyz
float64 izz
