# Allowed closed range of a double parameter.
float64 from_value
float64 to_value
float64 step  # 0 = any value in range; else from_value + k * step
