# Time stamp and coordinate frame attached to timestamped data.
builtin_interfaces/Time stamp  # when the data was acquired
string frame_id  # frame the data is expressed in
