# Named string value.
string key
string value
