# Message without fields, used as a pure signal.
