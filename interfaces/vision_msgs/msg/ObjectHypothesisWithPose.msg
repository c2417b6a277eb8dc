# Class hypothesis together with an uncertain object pose.
ObjectHypothesis hypothesis
geometry_msgs/PoseWithCovariance pose
