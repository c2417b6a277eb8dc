# Texture coordinate of a vertex.
float32 u
float32 v
