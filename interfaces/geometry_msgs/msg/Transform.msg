# Rigid transform: translation and rotation.
Vector3 translation  # m
Quaternion rotation
