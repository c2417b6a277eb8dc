# Diagnostic status of several components.
std_msgs/Header header
DiagnosticStatus[] status
