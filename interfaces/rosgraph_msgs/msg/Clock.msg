# Current time, published on /clock when simulated time is used.
builtin_interfaces/Time clock
