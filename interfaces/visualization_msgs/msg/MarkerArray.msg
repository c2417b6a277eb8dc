# Several markers in one message.
Marker[] markers
