# Force and torque acting on a body.
Vector3 force  # N
Vector3 torque  # N*m
