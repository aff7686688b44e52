"""Running a scene: the model and its step, lost-particle accounting, the run loop."""
