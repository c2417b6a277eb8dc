# Named float channel of a PointCloud, one value per point.
string name
float32[] values
