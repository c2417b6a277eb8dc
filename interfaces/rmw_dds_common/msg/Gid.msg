# Global identifier of a DDS entity.
char[16] data
