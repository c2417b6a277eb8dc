# Type, description and constraints of a parameter.
string name
uint8 type  # a ParameterType value
string description
string additional_constraints
bool read_only false  # true when fixed after declaration
bool dynamic_typing false  # true when the type may change
FloatingPointRange[<=1] floating_point_range  # only for double parameters
IntegerRange[<=1] integer_range  # only for integer parameters
