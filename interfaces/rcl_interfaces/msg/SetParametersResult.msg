# Outcome of setting parameters.
bool successful
string reason  # why it was refused; may be empty
