# After config/studies/free_objects_validation.yaml: the same free objects, the robot looking again after
# every touch but keeping every touch where it was met (episodes.object_motion.handling: ignore): the
# accuracy without the handling.
episodes:
  object_motion: {handling: ignore}
