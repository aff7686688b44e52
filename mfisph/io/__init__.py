"""Files: the CF trajectory writer and reader, and small tables."""
