# Parameters added, changed and removed on one node.
builtin_interfaces/Time stamp
string node  # fully qualified node name
Parameter[] new_parameters
Parameter[] changed_parameters
Parameter[] deleted_parameters
