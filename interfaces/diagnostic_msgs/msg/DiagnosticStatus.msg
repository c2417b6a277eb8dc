# Health report of one component.
# level values
byte OK=0
byte WARN=1
byte ERROR=2
byte STALE=3

byte level
string name  # component name
string message  # short summary
string hardware_id  # id of the device, if any
KeyValue[] values  # extra named values
