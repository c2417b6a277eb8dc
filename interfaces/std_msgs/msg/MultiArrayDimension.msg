# One dimension of a MultiArrayLayout.
string label  # dimension name
uint32 size  # element count along this dimension
uint32 stride  # size of this dimension times the sizes of all inner ones
