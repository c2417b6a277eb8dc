# Parameter names and prefixes found by a listing.
string[] names
string[] prefixes
