# Closed polygon given by its vertices.
Point32[] points  # in order; the last joins the first
