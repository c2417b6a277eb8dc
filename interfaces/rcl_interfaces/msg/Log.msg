# Log record, as published on /rosout.
# severity values of level
uint8 DEBUG=10
uint8 INFO=20
uint8 WARN=30
uint8 ERROR=40
uint8 FATAL=50

builtin_interfaces/Time stamp
uint8 level
string name  # logger name
string msg
string file  # source file
string function  # source function
uint32 line  # source line
