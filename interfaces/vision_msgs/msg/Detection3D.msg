# One 3-D detection: class hypotheses and box.
std_msgs/Header header
ObjectHypothesisWithPose[] results
BoundingBox3D bbox
string id  # instance or track id; may be empty
