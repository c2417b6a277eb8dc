# Class id with its score.
string class_id
float64 score  # confidence, usually 0..1
