# Class hypotheses for a whole input, without location.
std_msgs/Header header
ObjectHypothesis[] results
