# Parameter name with its value.
string name
ParameterValue value
