# Outcome of setting one logger level.
bool successful
string reason  # why it was refused; may be empty
