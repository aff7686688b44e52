"""What a run is of: the scene (YAML, validated) and the particles built from it."""
