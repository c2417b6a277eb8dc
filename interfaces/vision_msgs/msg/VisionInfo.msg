# Where a vision pipeline keeps its class metadata.
std_msgs/Header header
string method  # name of the producing method
string database_location  # file path, URL or parameter name
int32 database_version  # changes whenever the database changes
